#!/usr/bin/python3
"""Generates the CSV flattening of every LCM type in lcm_types/ for `softgrasp log2csv`
(host/softgrasp/comm/log_csv.cpp includes the output). The .lcm files stay the one source of
truth: a field added to a message appears in its CSV without a hand-written list to forget.

usage: lcm_csv_gen.py OUT_INCLUDES.inc OUT_FIELDS.inc FILE.lcm...
(OUT_INCLUDES: the #includes of the generated C++ types, at file scope; OUT_FIELDS: the
fields() overloads and SOFTGRASP_LCM_CSV_DECODERS, included inside log_csv.cpp's anonymous
namespace after its Row and Rows.)

Flattening rules (documented in log_csv.hpp):
  - primitive scalar: one column named as the field; boolean as 0/1; string quoted
  - fixed array name[3][3]: columns name_i_j
  - a nested struct: its fields flattened with their own names; a fixed array of structs
    finger[3] puts the element index after the member's name (p_HC_m_<f>_<axis>)
  - a variable-length array of structs (grasp_plan_t.contacts[num_contacts]): one row per
    element, the parent's other fields repeated, plus an index column named as the array
    without its trailing 's' (contact), first (right after the t_s that log_csv.cpp puts first)
Only the subset of LCM used by softgrasp is accepted; anything else stops the build with the
file and line named (exit 2).
"""
import os
import re
import sys

PRIMITIVES = {
    "int8_t": "integer", "int16_t": "integer", "int32_t": "integer", "int64_t": "integer",
    "byte": "integer", "float": "num", "double": "num", "boolean": "boolean", "string": "text",
}


class Field:
    def __init__(self, type_, name, dims, where):
        self.type, self.name, self.dims, self.where = type_, name, dims, where


def fail(where, msg):
    sys.stderr.write("%s: %s\n" % (where, msg))
    sys.exit(2)


def parse(path):
    text = open(path, encoding="utf-8").read()
    structs = {}
    package = None
    current = None
    for lineno, raw in enumerate(text.split("\n"), 1):
        where = "%s:%d" % (path, lineno)
        line = re.sub(r"//.*", "", raw).strip()
        if not line:
            continue
        m = re.match(r"package\s+(\w+)\s*;$", line)
        if m:
            package = m.group(1)
            continue
        m = re.match(r"struct\s+(\w+)\s*\{?$", line)
        if m:
            current = m.group(1)
            structs[current] = []
            continue
        if line in ("{", "}"):
            if line == "}":
                current = None
            continue
        m = re.match(r"([\w.]+)\s+(\w+)((?:\s*\[\s*\w+\s*\])*)\s*;$", line)
        if not m or current is None:
            fail(where, "cannot read this line (lcm_csv_gen.py knows fields, structs and package only): " + raw.strip())
        dims = [d.strip() for d in re.findall(r"\[\s*(\w+)\s*\]", m.group(3))]
        type_ = m.group(1).split(".")[-1]
        structs[current].append(Field(type_, m.group(2), dims, where))
    if package != "softgrasp":
        fail(path, "expected 'package softgrasp;'")
    return structs


import itertools
_counter = itertools.count()


def loops(dims, acc, name_expr, body, indent):
    """C++ nested loops over fixed dims; body(index_exprs, name_expr, indent) -> lines."""
    if not dims:
        return body(acc, name_expr, indent)
    i = "i%d" % next(_counter)
    lines = ["%sfor (int %s = 0; %s < %s; ++%s) {" % (indent, i, i, dims[0], i)]
    lines += loops(dims[1:], acc + [i], '%s + "_" + std::to_string(%s)' % (name_expr, i), body, indent + "  ")
    lines.append(indent + "}")
    return lines


def emit_fields(structs, sname, obj, prefix_idx, indent, skip=None):
    """Lines appending the columns of struct sname held in C++ expression obj to Row r.
    prefix_idx: element-index name suffixes of enclosing struct arrays (C++ string exprs)."""
    out = []
    for f in structs[sname]:
        if skip is not None and f.name == skip:
            continue
        for d in f.dims:
            if not d.isdigit():
                fail(f.where, "variable-length array %s[%s] is only supported for structs at the top level" % (f.name, d))
        suffix = "".join(' + "_" + %s' % p for p in prefix_idx)
        name_expr = 'std::string("%s")%s' % (f.name, suffix)
        if f.type in PRIMITIVES:
            kind = PRIMITIVES[f.type]

            def body(idx, nexpr, ind, f=f, kind=kind):
                v = "%s.%s%s" % (obj, f.name, "".join("[%s]" % i for i in idx))
                if kind == "num":
                    return ["%sr.num(%s, static_cast<double>(%s));" % (ind, nexpr, v)]
                if kind == "boolean":
                    return ["%sr.integer(%s, %s ? 1 : 0);" % (ind, nexpr, v)]
                if kind == "text":
                    return ["%sr.text(%s, %s);" % (ind, nexpr, v)]
                return ["%sr.integer(%s, static_cast<int64_t>(%s));" % (ind, nexpr, v)]

            out += loops(f.dims, [], name_expr, body, indent)
        elif f.type in structs:
            def body(idx, nexpr, ind, f=f):
                sub = "%s.%s%s" % (obj, f.name, "".join("[%s]" % i for i in idx))
                return emit_fields(structs, f.type, sub, prefix_idx + ["std::to_string(%s)" % i for i in idx], ind)

            out += loops(f.dims, [], name_expr, body, indent)
        else:
            fail(f.where, "unknown type %s" % f.type)
    return out


def main():
    if len(sys.argv) < 4:
        sys.stderr.write(__doc__)
        sys.exit(2)
    inc_path, out_path, files = sys.argv[1], sys.argv[2], sys.argv[3:]
    structs = {}
    for p in files:
        for k, v in parse(p).items():
            structs[k] = v
    names = sorted(structs)
    nested = {f.type for fs in structs.values() for f in fs if f.type in structs}
    messages = [n for n in names if n not in nested]
    head = "// Generated by tools/lcm_csv_gen.py from lcm_types/*.lcm: do not edit."
    write(inc_path, "\n".join([head] + ['#include "softgrasp/%s.hpp"' % n for n in names]) + "\n")
    lines = [head, ""]
    for n in names:
        varlen = [f for f in structs[n] if any(not d.isdigit() for d in f.dims)]
        lines.append("[[maybe_unused]] void fields(const %s& m, Rows& out) {" % n)
        if not varlen:
            lines.append("  Row r;")
            lines += emit_fields(structs, n, "m", [], "  ")
            lines.append("  out.push_back(r);")
        else:
            if len(varlen) != 1 or len(varlen[0].dims) != 1 or varlen[0].type not in structs:
                fail(varlen[0].where, "one variable-length array of structs per message is supported")
            v = varlen[0]
            index_col = v.name[:-1] if v.name.endswith("s") else v.name + "_index"
            lines.append("  for (int e = 0; e < static_cast<int>(m.%s.size()); ++e) {" % v.name)
            lines.append("    Row r;")
            lines.append('    r.integer("%s", e);' % index_col)  # right after t_s: time, index, values
            lines += emit_fields(structs, n, "m", [], "    ", skip=v.name)
            lines += emit_fields(structs, v.type, "m.%s[static_cast<size_t>(e)]" % v.name, [], "    ")
            lines.append("    out.push_back(r);")
            lines.append("  }")
        lines.append("}")
        lines.append("")
    lines.append("// Every message type of lcm_types/ (types that only appear inside another are left out).")
    lines.append("#define SOFTGRASP_LCM_CSV_DECODERS \\")
    lines.append(", \\\n".join('  decoder<%s>("%s")' % (n, n) for n in messages))
    write(out_path, "\n".join(lines) + "\n")


def write(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
