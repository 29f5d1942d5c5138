#!/usr/bin/python3
"""check_layers.py: the module layers of softgrasp, checked on the includes (docs/architecture.md).

Host modules (host/softgrasp/<module>/) are ordered from the bottom up; a file of a module may
include its own module's headers and those of modules below it, never one above:

  common < contact < geometry < mesh < grasp < synthesis < io < sim < fit < serial < can
         < flash < comm < plant < hil

(apps/ and python/ sit above all of them.) The firmware's portable core (firmware/core/) never
includes a port (firmware/ports/), a vendor or an operating-system header: only the C standard
library's freestanding and hosted headers it is allowed, and its own. The host may include the
firmware's public headers only (FIRMWARE_PUBLIC below).

  /usr/bin/python3 tools/check_layers.py [--root DIR]

Prints one line per violation (file:line: what and why) and exits 1 when there is one, 0 when
the tree keeps its layers, 2 on bad arguments or a missing tree. Standard library only.
"""
import argparse
import os
import re
import sys

HOST_ORDER = ["common", "contact", "geometry", "mesh", "grasp", "synthesis", "io", "sim", "fit",
              "serial", "can", "flash", "comm", "plant", "hil"]

# The C library headers the firmware core may use (C11 freestanding plus the hosted ones the core
# needs for its arithmetic and strings); anything else is a port's, a vendor's or an OS's.
CORE_SYSTEM_HEADERS = {"stdint.h", "stdbool.h", "stddef.h", "string.h", "math.h", "float.h", "limits.h",
                       "stdarg.h", "stdio.h", "stdlib.h", "assert.h"}

# The firmware headers the host may include: the wire protocols and codecs both sides share (one
# source for every frame: the hand's CAN protocol, SLCAN, Dynamixel 1.0, the F/T sensor's
# frames, the servo units) and the hand's configuration and kinematics. The supervisor, the
# control law's internals and the port contract stay the firmware's own.
FIRMWARE_PUBLIC = {"hand_protocol.h", "slcan.h", "dynamixel.h", "ft_sensor.h", "servo_map.h", "hand.h", "kinematics.h"}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def sources(top, exts):
    for dp, _, fs in os.walk(top):
        for f in sorted(fs):
            if f.endswith(exts):
                yield os.path.join(dp, f)


def includes(path):
    with open(path, errors="replace") as f:
        for n, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                yield n, m.group(1), m.group(2)


def check(root):
    bad = []
    rank = {m: i for i, m in enumerate(HOST_ORDER)}
    host = os.path.join(root, "host", "softgrasp")
    for mod in sorted(os.listdir(host)):
        if not os.path.isdir(os.path.join(host, mod)):
            continue
        if mod not in rank:
            bad.append("%s: module '%s' has no place in the layer order (add it to HOST_ORDER and docs/architecture.md)"
                       % (os.path.relpath(os.path.join(host, mod), root), mod))
            continue
        for path in sources(os.path.join(host, mod), (".cpp", ".hpp", ".h")):
            rel = os.path.relpath(path, root)
            for n, _, inc in includes(path):
                m = re.match(r"softgrasp/([a-z_]+)/", inc)
                if m and m.group(1) in rank and rank[m.group(1)] > rank[mod]:
                    bad.append("%s:%d: %s includes %s: '%s' is above '%s' in the layers" % (rel, n, mod, inc, m.group(1), mod))
                fw = re.match(r"softgrasp_fw/(.+)", inc)
                if fw and fw.group(1) not in FIRMWARE_PUBLIC:
                    bad.append("%s:%d: includes the firmware's internal %s (public: %s)" % (rel, n, inc, ", ".join(sorted(FIRMWARE_PUBLIC))))
    core = os.path.join(root, "firmware", "core")
    for path in sources(core, (".c", ".h")):
        rel = os.path.relpath(path, root)
        for n, kind, inc in includes(path):
            if kind == "<" and inc not in CORE_SYSTEM_HEADERS:
                bad.append("%s:%d: the portable core includes <%s> (a port's, vendor's or OS header)" % (rel, n, inc))
            if kind == '"' and ("ports/" in inc or inc.startswith("port_") and inc != "softgrasp_fw/port.h"):
                bad.append("%s:%d: the portable core includes the port header \"%s\"" % (rel, n, inc))
    return bad


def main():
    ap = argparse.ArgumentParser(description="Check softgrasp's module layers on the includes.")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    a = ap.parse_args()
    if not os.path.isdir(os.path.join(a.root, "host", "softgrasp")):
        sys.stderr.write("check_layers: --root %s: no host/softgrasp/ there\n" % a.root)
        sys.exit(2)
    bad = check(a.root)
    for b in bad:
        print(b)
    print("check_layers: %d violation%s" % (len(bad), "" if len(bad) == 1 else "s"))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
