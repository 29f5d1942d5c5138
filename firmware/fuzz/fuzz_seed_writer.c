/* fuzz_seed_writer.c - writes the structured seeds of fuzz_seeds.h as libFuzzer seed corpora:
 *   fuzz_seed_writer DIR   ->  DIR/<target>/seed-<k> for every target of fuzz_targets.h
 * (firmware/fuzz/fuzz.mk passes DIR/<target> to each fuzzer after its own corpus directory).
 * Exit 2 when a file cannot be written. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz_seeds.h"

static int write_seed(const char *dir, const char *target, int k, const uint8_t *b, size_t n) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, target);
  if (mkdir(path, 0755) != 0 && errno != EEXIST) { fprintf(stderr, "fuzz_seed_writer: cannot create %s: %s\n", path, strerror(errno)); return 2; }
  snprintf(path, sizeof path, "%s/%s/seed-%d", dir, target, k);
  FILE *f = fopen(path, "wb");
  if (!f) { fprintf(stderr, "fuzz_seed_writer: cannot write %s: %s\n", path, strerror(errno)); return 2; }
  const int ok = fwrite(b, 1, n, f) == n;
  if (fclose(f) != 0 || !ok) { fprintf(stderr, "fuzz_seed_writer: cannot write %s: %s\n", path, strerror(errno)); return 2; }
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 2) { fprintf(stderr, "usage: fuzz_seed_writer DIR\n"); return 2; }
  if (mkdir(argv[1], 0755) != 0 && errno != EEXIST) { fprintf(stderr, "fuzz_seed_writer: cannot create %s: %s\n", argv[1], strerror(errno)); return 2; }
  uint8_t b[SG_FUZZ_SEED_MAX];
  int rc = 0;
  rc |= write_seed(argv[1], "ft_sensor", 0, b, sg_seed_ft_sensor(b, sizeof b));
  rc |= write_seed(argv[1], "dynamixel", 0, b, sg_seed_dynamixel(b, sizeof b));
  rc |= write_seed(argv[1], "slcan", 0, b, sg_seed_slcan(b, sizeof b));
  rc |= write_seed(argv[1], "host", 0, b, sg_seed_host(b, sizeof b));
  for (int v = 0; v < SG_SEED_CONTROL_VARIANTS; ++v) rc |= write_seed(argv[1], "control", v, b, sg_seed_control(b, sizeof b, v));
  return rc ? 2 : 0;
}
