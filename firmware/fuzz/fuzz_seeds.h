/* fuzz_seeds.h - structured seed inputs of the fuzz targets (fuzz_targets.h): byte strings that
 * reach each parser's deep states from the first run (a sensor start-up through to RUN, servo
 * status replies, SLCAN lines, a host grasp sequence, a grasp against devices through to the
 * force limit). One source for both fuzzers: fuzz_smoke.c mutates them inside `make test`, and
 * fuzz_seed_writer.c writes them as libFuzzer's seed corpus for `make fuzz`. Each builder writes
 * at most cap bytes to b and returns the length. */
#ifndef SOFTGRASP_FW_FUZZ_SEEDS_H
#define SOFTGRASP_FW_FUZZ_SEEDS_H
#include <stddef.h>
#include <stdint.h>

#define SG_FUZZ_SEED_MAX 1024 /* bytes: the longest seed (and fuzz_smoke's input bound) */

size_t sg_seed_ft_sensor(uint8_t *b, size_t cap);
size_t sg_seed_dynamixel(uint8_t *b, size_t cap);
size_t sg_seed_slcan(uint8_t *b, size_t cap);
size_t sg_seed_host(uint8_t *b, size_t cap);
/* variant 0..SG_SEED_CONTROL_VARIANTS-1: the start state and the hold mode differ */
#define SG_SEED_CONTROL_VARIANTS 4
size_t sg_seed_control(uint8_t *b, size_t cap, int variant);
#endif
