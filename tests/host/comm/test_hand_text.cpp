// Suite for comm/hand_text: the host's words for the hand's numbers come from the protocol's
// lists (hand_protocol.h: SG_MODE_LIST, SG_REASON_LIST, SG_FAULT_LIST). The expected names and
// numbers are the protocol as documented (firmware/README.md, lcm_types/): modes 0 IDLE .. 4
// RELEASE, fault bit 2 FT_SILENT, bit 12 CONFIG, reason 0xFF periodic; the LCM types' comments
// state the same numbering as the list.
#include "sg_test.hpp"

#include "softgrasp/comm/hand_text.hpp"
extern "C" {
#include "softgrasp_fw/hand_protocol.h"
}

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

static void modes_are_named_by_their_protocol_numbers(void**) {
  const char* expected[] = {"IDLE", "APPROACH", "GRASP", "HOLD", "RELEASE"};
  assert_int_equal(SG_MODE_COUNT_, 5);
  for (int m = 0; m < 5; ++m) {
    assert_string_equal(softgrasp::comm::mode_name(m), expected[m]);
    assert_int_equal(softgrasp::comm::parse_mode(expected[m]), m);
    assert_int_equal(softgrasp::comm::parse_mode(std::to_string(m)), m);
  }
  assert_string_equal(softgrasp::comm::mode_name(5), "unknown mode");
  assert_string_equal(softgrasp::comm::mode_name(-1), "unknown mode");
  assert_int_equal(softgrasp::comm::parse_mode("hold"), SG_MODE_HOLD);
  assert_int_equal(softgrasp::comm::parse_mode("grip"), -1);
}

static void fault_bits_are_named_and_unknown_bits_numbered(void**) {
  assert_int_equal(SG_FAULT_COUNT_, 13);
  assert_int_equal(SG_FAULT_ALL_, 0x1FFF);
  assert_int_equal(SG_FAULT_FT_SILENT, 1 << 2);
  assert_int_equal(SG_FAULT_CONFIG, 1 << 12);
  assert_string_equal(softgrasp::comm::fault_names(0).c_str(), "none");
  assert_string_equal(softgrasp::comm::fault_names(SG_FAULT_SETPOINT_STALE).c_str(), "SETPOINT_STALE");
  assert_string_equal(softgrasp::comm::fault_names((1u << 2) | (1u << 12)).c_str(), "FT_SILENT|CONFIG");
  assert_string_equal(softgrasp::comm::fault_names(1u << 13).c_str(), "bit13");
  // every bit of ALL has a name (no "bit" in the list of all of them)
  assert_null(strstr(softgrasp::comm::fault_names(SG_FAULT_ALL_).c_str(), "bit"));
}

static void reasons_are_the_hosts_words(void**) {
  assert_string_equal(softgrasp::comm::reason_name(0), "boot");
  assert_string_equal(softgrasp::comm::reason_name(1), "host request");
  assert_string_equal(softgrasp::comm::reason_name(6), "release done");
  assert_string_equal(softgrasp::comm::reason_name(0xFF), "periodic");
  assert_string_equal(softgrasp::comm::reason_name(200), "unknown reason");
}

static void the_lcm_types_state_the_lists_numbering(void**) {
  const std::string legend = softgrasp::comm::mode_legend();
  assert_string_equal(legend.c_str(), "0 IDLE, 1 APPROACH, 2 GRASP, 3 HOLD, 4 RELEASE");
  for (const char* f : {"/lcm_types/hand_status_t.lcm", "/lcm_types/hand_command_t.lcm", "/lcm_types/README.md"}) {
    const std::string text = slurp(std::string(SOFTGRASP_SOURCE_DIR) + f);
    SG_ASSERT_TRUE_MSG(text.find(legend) != std::string::npos, "%s does not state the modes as '%s'", f, legend.c_str());
  }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(modes_are_named_by_their_protocol_numbers),
      cmocka_unit_test(fault_bits_are_named_and_unknown_bits_numbered),
      cmocka_unit_test(reasons_are_the_hosts_words),
      cmocka_unit_test(the_lcm_types_state_the_lists_numbering),
  };
  return cmocka_run_group_tests_name("hand_text", tests, nullptr, nullptr);
}
