/* version.h - what every softgrasp program says with --version and every JSON output carries:
 * the project's version (CMakeLists.txt's project VERSION) and the git commit it was built from
 * (`git describe --always --dirty`, "-dirty" for uncommitted changes; "unknown" outside a git
 * checkout). Generated at every build by cmake/version_info.cmake. C, so that the firmware's
 * POSIX port says it too. */
#ifndef SOFTGRASP_COMMON_VERSION_H
#define SOFTGRASP_COMMON_VERSION_H

#ifdef __cplusplus
extern "C" {
#endif

extern const char softgrasp_version[]; /* "0.1.0" */
extern const char softgrasp_commit[];  /* "6bfdc77a1b2c", "6bfdc77a1b2c-dirty" or "unknown" */

#ifdef __cplusplus
}
#endif

#endif
