#!/usr/bin/env python3
"""cli_fuzz: a mutation fuzzer of the softgrasp command line, standard library only.

Seeds are the repository's own inputs: the example documents (YAML and JSON), a plan written by
`softgrasp plan --out`, the fit CSVs, the example meshes, and an LCM log made by
`softgrasp plan --publish --lcm-url file://...`. Each case mutates one seed, structurally
(documents: a number replaced by an extreme value, a key deleted, duplicated or renamed, a value
of the wrong type, a line duplicated or cut out, deep nesting, an alias bomb; CSVs: cells, rows
and headers; logs: event headers) or byte-wise (bits flipped, bytes inserted, deleted or
overwritten, a cut anywhere), and runs the command that reads it, in its own process group,
under a time limit and a memory limit (RLIMIT_AS). Outcome classes:

  ok        exit 0 or 1 (an answer: feasible or not, held or not, data lost or not)
  refused   exit 2 with one line on stderr naming a field, a file or an option
  unnamed   exit 2, but the message is not one line or names nothing            (a defect)
  internal  exit 3 "internal error"                                              (a defect)
  crash     killed by a signal (SIGSEGV, SIGABRT, ...) or any other exit code   (a defect)
  hang      still running at the time limit (killed with its process group)    (a defect)
  memory    the memory limit was hit (std::bad_alloc, an mmap failure)         (a defect)

The run exits 1 when any case is crash, hang, internal or memory (unnamed is reported but,
unless --strict, not fatal); each such case's input and command are kept in --keep DIR. The
same --seed gives the same cases.

  /usr/bin/python3 tools/cli_fuzz.py --bin build/bin/softgrasp --seconds 45 --seed 1
"""

import argparse
import json
import os
import random
import re
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

INTERESTING_NUMBERS = ["0", "-0", "-1", "1e-320", "1e308", "-1e308", "1e999", "-1e999", "1e99", "1.2e29",
                       "nan", ".nan", ".inf", "-.inf", "9223372036854775807", "-9223372036854775808",
                       "18446744073709551616", "4294967295", "2147483648", "0.5", "1e-9", "3.0e7", "123456789",
                       "0x10", "1e", "--1", "\"7\"", "[]", "{}", "null", "true"]
INTERESTING_INTS = [0, 1, 0x7F, 0x80, 0xFF, 0x7FFF, 0x8000, 0xFFFF, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF]


# ---- seeds ----------------------------------------------------------------------------------

class Seed:
    """One input file and how the CLI reads it: args with {} for the (mutated) file's path."""

    def __init__(self, name, data, kind, args, ext):
        self.name, self.data, self.kind, self.args, self.ext = name, data, kind, args, ext


def read(path):
    with open(path, "rb") as f:
        return f.read()


def lcm_log_event(number, utime, channel, payload):
    ch = channel.encode()
    return struct.pack(">IqqII", 0xEDA1DA01, number, utime, len(ch), len(payload)) + ch + payload


def make_seeds(binary, work):
    ex = os.path.join(ROOT, "examples")
    seeds = []
    doc = lambda name, args: seeds.append(Seed(name, read(os.path.join(ex, name)), "doc", args, os.path.splitext(name)[1]))
    doc("apple_default.yaml", ["eval", "{}"])
    doc("sphere_two_fingers.json", ["eval", "--json", "{}"])
    doc("apple_plan.yaml", ["plan", "--method", "exhaustive", "--nodes", "40", "--quiet", "{}"])
    doc("sim_proposal_llr.yaml", ["sim", "{}", "--out", "{out}", "--duration", "0.05"])
    doc("batch_produce.yaml", ["batch", "{}", "--shard", "0/24"])
    for name in ("proposal_llr_2f.yaml",):
        seeds.append(Seed("hands/" + name, read(os.path.join(ex, "hands", name)), "doc",
                          ["sim", "{scenario_with_hand}", "--out", "{out}", "--duration", "0.02"], ".yaml"))
    # A plan, as `softgrasp plan --out` writes it, read back by eval and sim --hold; and an LCM log
    # with its grasp_plan_t (plan --publish to a file:// provider).
    plan_json = os.path.join(work, "seed_plan.json")
    log = os.path.join(work, "seed.lcmlog")
    r = subprocess.run([binary, "plan", os.path.join(ex, "apple_plan.yaml"), "--quiet", "--method", "exhaustive",
                        "--nodes", "60", "--out", plan_json, "--publish", "--lcm-url", "file://" + log + "?mode=w"],
                       capture_output=True, timeout=600)
    if os.path.exists(plan_json):
        seeds.append(Seed("seed_plan.json", read(plan_json), "doc", ["eval", "{}"], ".json"))
        seeds.append(Seed("seed_plan.json(hold)", read(plan_json), "doc", ["sim", "--hold", "{}"], ".json"))
    else:
        sys.stderr.write("cli_fuzz: note: no seed plan (%s)\n" % r.stderr.decode(errors="replace").strip())
    if os.path.exists(log) and os.path.getsize(log) > 28:
        one = read(log)
        # The one event repeated with its numbers and times advanced, on two channels.
        ch_len, d_len = struct.unpack(">II", one[20:28])
        payload = one[28 + ch_len:28 + ch_len + d_len]
        events = b"".join(lcm_log_event(i, 1000 * i, "SOFTGRASP_PLAN" if i % 3 else "OTHER", payload) for i in range(40))
        seeds.append(Seed("seed.lcmlog", events, "log", ["log2csv", "{}", "--out", "{out}"], ".lcmlog"))
    fit = os.path.join(ex, "fit")
    csv = lambda name, args: seeds.append(Seed("fit/" + name, read(os.path.join(fit, name)), "csv", args, ".csv"))
    csv("apple_plate.csv", ["fit", "normal", "{}", "--object-radius-m", "0.04"])
    csv("apple_indenter.csv", ["fit", "normal", "{}", "--indenter-radius-m", "0.005", "--object-radius-m", "0.04"])
    csv("apple_yield.csv", ["fit", "normal", "{}", "--object-radius-m", "0.04"])
    csv("apple_tangential.csv", ["fit", "tangential", "{}", "--indenter-radius-m", "0.005", "--object-radius-m", "0.04",
                                 "--E-star-Pa", "2.3e6"])
    csv("apple_path.csv", ["fit", "path", "{}", "--indenter-radius-m", "0.005", "--object-radius-m", "0.04",
                           "--E-star-Pa", "2.3e6", "--G-star-Pa", "9e5", "--mu", "0.36"])
    csv("fingertip.csv", ["fit", "fingertip", "{}", "--fingertip-radius-m", "0.0125"])
    for name in ("pepper_lobed.ply", "apple_dimpled.ply"):
        data = read(os.path.join(ex, "objects", name))
        seeds.append(Seed("objects/" + name, data, "mesh", ["fit", "shape", "{}", "--units", "mm"], ".ply"))
    # The same mesh through a document (object.mesh.file), as plan/eval/sim read it.
    seeds.append(Seed("objects/pepper_lobed.ply(eval)", read(os.path.join(ex, "objects", "pepper_lobed.ply")), "mesh",
                      ["eval", "{mesh_doc}"], ".ply"))
    # A cube (8 vertices: too few for fit shape; read through a document) in OBJ, binary STL, ASCII PLY.
    seeds.append(Seed("objects/cube.obj", cube_obj(), "mesh", ["eval", "{mesh_doc}"], ".obj"))
    seeds.append(Seed("objects/cube.stl", cube_stl(), "mesh", ["eval", "{mesh_doc}"], ".stl"))
    seeds.append(Seed("objects/cube_ascii.ply", read(os.path.join(ROOT, "tests", "data", "mesh", "cube_ascii.ply")), "mesh",
                      ["eval", "{mesh_doc}"], ".ply"))
    return seeds


CUBE_V = [(x * 40 - 20, y * 40 - 20, z * 40 - 20) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
CUBE_F = [(0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4), (2, 6, 3), (3, 6, 7), (0, 4, 2), (2, 4, 6),
          (1, 3, 5), (3, 7, 5)]


def cube_obj():
    return ("".join("v %g %g %g\n" % v for v in CUBE_V) + "".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in CUBE_F)).encode()


def cube_stl():
    out = b"binary cube".ljust(80, b" ") + struct.pack("<I", len(CUBE_F))
    for f in CUBE_F:
        out += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *CUBE_V[i]) for i in f) + b"\0\0"
    return out


# ---- mutations --------------------------------------------------------------------------------

def byte_mutation(rng, data):
    b = bytearray(data)
    if not b:
        return bytes(rng.randrange(256) for _ in range(rng.randrange(1, 64)))
    op = rng.randrange(8)
    if op == 0:  # flip bits
        for _ in range(rng.randrange(1, 5)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
    elif op == 1:  # cut anywhere
        del b[rng.randrange(len(b)):]
    elif op == 2:  # delete a run
        i = rng.randrange(len(b))
        del b[i:i + rng.randrange(1, 64)]
    elif op == 3:  # insert random bytes
        i = rng.randrange(len(b) + 1)
        b[i:i] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 32)))
    elif op == 4:  # an interesting 32-bit value, either endianness
        i = rng.randrange(max(1, len(b) - 3))
        v = rng.choice(INTERESTING_INTS)
        b[i:i + 4] = struct.pack(rng.choice(["<I", ">I"]), v)
    elif op == 5:  # duplicate a chunk
        i = rng.randrange(len(b))
        chunk = b[i:i + rng.randrange(1, 256)]
        j = rng.randrange(len(b) + 1)
        b[j:j] = chunk
    elif op == 6:  # overwrite with 0x00 / 0xFF
        i = rng.randrange(len(b))
        n = rng.randrange(1, 16)
        b[i:i + n] = bytes([rng.choice([0, 0xFF])]) * min(n, len(b) - i)
    else:  # a NUL or a newline somewhere
        i = rng.randrange(len(b) + 1)
        b[i:i] = rng.choice([b"\0", b"\n", b"\r", b"\x1b[2J"])
    return bytes(b)


NUMBER_RE = re.compile(rb"(?<![\w.])-?\d+(\.\d+)?([eE][-+]?\d+)?(?![\w.])")
KEY_RE = re.compile(rb"^(\s*-?\s*)([A-Za-z_][A-Za-z0-9_]*):", re.M)


def text_mutation(rng, data):
    """Structure-aware edits of YAML/JSON/CSV text (no parser needed)."""
    op = rng.randrange(10)
    lines = data.split(b"\n")
    if op <= 2:  # a number replaced by an extreme one
        nums = list(NUMBER_RE.finditer(data))
        if nums:
            m = rng.choice(nums)
            return data[:m.start()] + rng.choice(INTERESTING_NUMBERS).encode() + data[m.end():]
    if op == 3 and len(lines) > 1:  # a line deleted
        del lines[rng.randrange(len(lines))]
        return b"\n".join(lines)
    if op == 4 and lines:  # a line duplicated (YAML: a duplicate key)
        i = rng.randrange(len(lines))
        lines.insert(i, lines[i])
        return b"\n".join(lines)
    if op == 5:  # a key renamed or its value replaced by another type
        keys = list(KEY_RE.finditer(data))
        if keys:
            m = rng.choice(keys)
            if rng.random() < 0.5:
                return data[:m.start(2)] + rng.choice([b"bogus", m.group(2) + b"x", b"", b"mass_kg", b"file"]) + data[m.end(2):]
            end = data.find(b"\n", m.end())
            end = len(data) if end < 0 else end
            value = rng.choice([b" []", b" {}", b" ~", b" 'text'", b" [1, 2, 3]", b" {a: 1}", b" -1", b" 1e999", b" *nope",
                                b" &a [*a]", b" !!binary AAAA"])
            return data[:m.end()] + value + data[end:]
    if op == 6:  # deep nesting
        depth = rng.choice([70, 500, 5000, 100000])
        return data + b"\nextra: " + b"[" * depth + b"]" * depth + b"\n"
    if op == 7:  # an alias bomb
        bomb = b"\nb0: &b0 [x, x, x, x, x, x, x, x, x]\n" + b"".join(
            b"b%d: &b%d [*b%d, *b%d, *b%d, *b%d, *b%d, *b%d, *b%d, *b%d, *b%d]\n" % ((i, i) + (i - 1,) * 9) for i in range(1, 8))
        return data + bomb
    if op == 8 and len(lines) > 2:  # lines swapped or indentation changed
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        if rng.random() < 0.5:
            lines[i], lines[j] = lines[j], lines[i]
        else:
            lines[i] = b" " * rng.randrange(0, 9) + lines[i].lstrip()
        return b"\n".join(lines)
    if op == 9 and data:  # cut at a line or a token boundary
        cuts = [m.start() for m in re.finditer(rb"[\s,:\]\}]", data)]
        if cuts:
            return data[:rng.choice(cuts)]
    return byte_mutation(rng, data)


def json_mutation(rng, data):
    """Tree edits of a JSON document."""
    try:
        tree = json.loads(data)
    except ValueError:
        return text_mutation(rng, data)
    nodes = []

    def walk(n, parent, key):
        nodes.append((parent, key, n))
        if isinstance(n, dict):
            for k, v in list(n.items()):
                walk(v, n, k)
        elif isinstance(n, list):
            for i, v in enumerate(n):
                walk(v, n, i)
    walk(tree, None, None)
    parent, key, node = rng.choice(nodes)
    op = rng.randrange(6)
    replacement = rng.choice([0, -1, 1e308, -1e308, 1e-320, 2 ** 63, -(2 ** 63), 2 ** 64, None, True, "x", [], {}, [1e308] * 3,
                              0.5, 1e9])
    text = None
    if parent is not None:
        if op == 0:
            parent[key] = replacement
        elif op == 1:
            del parent[key]
        elif op == 2 and isinstance(parent, dict):
            parent["unknown_" + str(key)] = node
        elif op == 3 and isinstance(parent, list):
            parent.extend([node] * rng.choice([1, 10, 1000]))
        elif op == 4 and isinstance(parent, dict):  # a duplicate key, textually
            text = json.dumps(tree)
            dup = json.dumps({key: replacement})[1:-1]
            text = text[:-1] + (", " if len(tree) else "") + dup + "}" if isinstance(tree, dict) else text
        else:
            parent[key] = {"nested": node}
    out = text if text is not None else json.dumps(tree)
    if rng.random() < 0.2:  # numbers JSON cannot hold
        out = re.sub(r"1e\+?308", rng.choice(["1e999", "1e308", "-1e999"]), out, count=1)
    return out.encode()


def log_mutation(rng, data):
    """Event-header aware edits of an LCM log, else bytes."""
    offs = [m.start() for m in re.finditer(re.escape(struct.pack(">I", 0xEDA1DA01)), data)]
    if not offs or rng.random() < 0.4:
        return byte_mutation(rng, data)
    b = bytearray(data)
    o = rng.choice(offs)
    field = rng.choice([(0, 4), (4, 8), (12, 8), (20, 4), (24, 4)])
    if field[1] == 4:
        b[o + field[0]:o + field[0] + 4] = struct.pack(">I", rng.choice(INTERESTING_INTS + [rng.randrange(1 << 32)]))
    else:
        b[o + field[0]:o + field[0] + 8] = struct.pack(">Q", rng.randrange(1 << 64))
    if rng.random() < 0.3:
        del b[rng.randrange(len(b)):]
    return bytes(b)


def mesh_mutation(rng, data):
    header_end = data.find(b"end_header\n")
    if data.startswith(b"ply") and header_end > 0 and rng.random() < 0.5:
        head, body = data[:header_end + 11], data[header_end + 11:]
        if rng.random() < 0.6:
            return text_mutation(rng, head) + body
        return head + byte_mutation(rng, body)
    if data[:1].isalpha() and b"\0" not in data[:200]:  # OBJ / ASCII
        return text_mutation(rng, data) if rng.random() < 0.6 else byte_mutation(rng, data)
    return byte_mutation(rng, data)


def mutate(rng, seed):
    data = seed.data
    for _ in range(1 if rng.random() < 0.7 else rng.randrange(2, 5)):
        if seed.kind == "doc":
            data = json_mutation(rng, data) if seed.ext == ".json" and rng.random() < 0.6 else text_mutation(rng, data)
        elif seed.kind == "csv":
            data = text_mutation(rng, data) if rng.random() < 0.7 else byte_mutation(rng, data)
        elif seed.kind == "log":
            data = log_mutation(rng, data)
        else:
            data = mesh_mutation(rng, data)
    return data


# ---- running one case -----------------------------------------------------------------------

CLASSES = ["ok", "refused", "unnamed", "internal", "crash", "hang", "memory"]
DEFECTS = {"internal", "crash", "hang", "memory"}


def limits(mem_bytes):
    def apply():
        resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    return apply


def names_something(line, path, args):
    if path and os.path.basename(path) in line:
        return True
    if re.search(r"--[a-z][a-z-]*", line) or re.search(r"\b[A-Z]{2,}\b", line):  # an option or an argument (PLAN, SCENARIO)
        return True
    if re.search(r"[A-Za-z_]+(\[\d+\])?(\.[A-Za-z_]+(\[\d+\])?)+", line) or re.search(r"[A-Za-z_]+\[\d+\]", line):
        return True  # a dotted field path: object.mass_kg, loads[2].wrench
    return bool(re.search(r"\b[a-z_]+_(m|N|Pa|kg|s|rad|m_s2|kg_m3)\b", line) or "'" in line)


def classify(rc, err, path, args):
    if rc is None:
        return "hang"
    if rc in (0, 1):
        return "ok"
    text = err.decode(errors="replace")
    if "bad_alloc" in text or "cannot allocate" in text.lower() or "out of memory" in text.lower():
        return "memory"
    if rc == 2:
        lines = [l for l in text.split("\n") if l.strip()]
        return "refused" if len(lines) == 1 and names_something(lines[0], path, args) else "unnamed"
    if rc == 3:
        return "internal"
    return "crash"


def run_case(binary, args, timeout_s, mem_bytes, cwd):
    p = subprocess.Popen([binary] + args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         cwd=cwd, preexec_fn=limits(mem_bytes), start_new_session=True)
    try:
        _, err = p.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        return None, b""
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)  # anything the case left behind in its group
        except ProcessLookupError:
            pass
    rc = p.returncode
    return (rc if rc >= 0 else 128 - rc), err


def case_args(seed, path, case_dir):
    out = []
    for a in seed.args:
        if a == "{}":
            out.append(path)
        elif a == "{out}":
            out.append(os.path.join(case_dir, "out"))
        elif a == "{mesh_doc}":
            doc = os.path.join(case_dir, "mesh_object.yaml")
            with open(doc, "w") as f:
                f.write("object: {preset: sweet_pepper, mesh: {file: %s, units: mm}}\nfingertip: {preset: dragon_skin_30}\n"
                        "contacts:\n  - {point_m: [0.02, 0, 0], push_dir: [-1, 0, 0]}\n  - {point_m: [-0.02, 0, 0], push_dir: [1, 0, 0]}\n"
                        "loads: [{family: gravity, directions: 6}]\n" % os.path.basename(path))
            out.append(doc)
        elif a == "{scenario_with_hand}":
            sc = os.path.join(case_dir, "scenario.yaml")
            with open(os.path.join(ROOT, "examples", "sim_proposal_llr.yaml")) as f:
                text = f.read()
            with open(sc, "w") as f:  # the example scenario with the (mutated) hand file
                f.write(re.sub(r"(?m)^hand: .*$", "hand: {file: %s}" % os.path.basename(path), text))
            out.append(sc)
        else:
            out.append(a)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin", "softgrasp"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=60.0, help="stop starting cases after this long")
    ap.add_argument("--cases", type=int, default=0, help="stop after this many cases (0: --seconds decides)")
    ap.add_argument("--timeout", type=float, default=60.0, help="a case still running after this long is a hang [s]")
    ap.add_argument("--mem-mib", type=int, default=2048, help="address-space limit of a case [MiB]")
    ap.add_argument("--keep", default="", help="directory for the inputs of defect cases (default: none kept)")
    ap.add_argument("--only", default="", help="seeds whose name contains this")
    ap.add_argument("--strict", action="store_true", help="unnamed refusals are defects too")
    ap.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    a = ap.parse_args()
    # Each case runs in its own directory: a relative --bin (make fuzz passes build/bin/softgrasp)
    # is resolved once, here, against the caller's directory.
    a.bin = os.path.abspath(a.bin)
    if not os.access(a.bin, os.X_OK):
        sys.exit("cli_fuzz: %s is not built (make build)" % a.bin)
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="softgrasp-fuzz-")
    counts = {c: 0 for c in CLASSES}
    per_seed = {}
    defects = []
    t0 = time.monotonic()
    n = 0
    try:
        seeds = [s for s in make_seeds(a.bin, work) if a.only in s.name]
        if not seeds:
            sys.exit("cli_fuzz: no seeds")
        while (a.cases and n < a.cases) or (not a.cases and time.monotonic() - t0 < a.seconds):
            seed = seeds[n % len(seeds)] if n < len(seeds) else rng.choice(seeds)
            data = mutate(rng, seed)
            case_dir = os.path.join(work, "case%06d" % n)
            os.mkdir(case_dir)
            path = os.path.join(case_dir, "input" + seed.ext)
            with open(path, "wb") as f:
                f.write(data)
            args = case_args(seed, path, case_dir)
            rc, err = run_case(a.bin, args, a.timeout, a.mem_mib << 20, case_dir)
            cls = classify(rc, err, path, args)
            counts[cls] += 1
            per_seed.setdefault(seed.name, {c: 0 for c in CLASSES})[cls] += 1
            defect = cls in DEFECTS or (a.strict and cls == "unnamed")
            if defect or cls == "unnamed":
                line = err.decode(errors="replace").strip().replace("\n", " | ")[:300]
                if defect:
                    defects.append((n, seed.name, cls, rc, " ".join(args), line))
                    sys.stderr.write("cli_fuzz: case %d (%s): %s, exit %s: %s\n  %s\n" % (n, seed.name, cls, rc, " ".join(args), line))
                elif counts["unnamed"] <= 20:
                    sys.stderr.write("cli_fuzz: note: case %d (%s): exit 2 without a one-line named message: %s\n" % (n, seed.name, line))
                if a.keep:
                    keep = os.path.join(a.keep, "%s-%06d" % (cls, n))
                    shutil.copytree(case_dir, keep, dirs_exist_ok=True)
                    with open(os.path.join(keep, "command"), "w") as f:
                        f.write(" ".join([a.bin] + args) + "\n")
            shutil.rmtree(case_dir, ignore_errors=True)
            n += 1
    finally:
        shutil.rmtree(work, ignore_errors=True)
    elapsed = time.monotonic() - t0
    summary = {"cases": n, "seconds": round(elapsed, 1), "seed": a.seed, "classes": counts,
               "defects": len(defects), "per_seed": per_seed}
    if a.json:
        print(json.dumps(summary))
    else:
        print("cli_fuzz: %d cases in %.0f s (seed %d)" % (n, elapsed, a.seed))
        print("  " + ", ".join("%s %d" % (c, counts[c]) for c in CLASSES))
        for name, c in sorted(per_seed.items()):
            print("  %-34s " % name + " ".join("%s %d" % (k, v) for k, v in c.items() if v))
        print("cli_fuzz: %d defect(s): crash %d, hang %d, internal %d, memory %d" %
              (len(defects), counts["crash"], counts["hang"], counts["internal"], counts["memory"]))
    sys.exit(1 if defects else 0)


if __name__ == "__main__":
    main()
