#!/usr/bin/python3
"""The documentation check: README.md and docs/**/*.md (Debian's python3, standard library only).

Prints a CMocka-style summary that tests/run_suites.sh counts (one test case per check below):

  links     every relative link and image resolves to a file or directory of the repository, and
            every #anchor to a heading of its target page (GitHub's slugs);
  paths     no machine-local paths (/work/, /home/, /root/; /tmp/ only inside code), no links or
            mentions of reference/*.md files (not in the repository), no development history
            ("issue N", "this session", "next issue");
  commands  every line of a fenced ```sh, ```bash or ```console block (console: the lines after
            "$ ") is checked:
              - run, when it is cheap (the repository's programs and scripts, and mkdir/ls/cat),
                in a scratch directory that mirrors the repository (examples/ copied, build/bin
                and the other build outputs linked, everything else written there), with its exit
                status checked (0, or the block's <!-- check: exit=N -->);
              - help, when it is expensive or needs root, LCM, a bus or hardware (programs such as
                softgrasp-hil, `softgrasp run`, lines ending in '&', synopsis lines with [options]
                or placeholders, blocks marked <!-- check: help -->): the program's --help is run
                and every --option the line uses must appear in it;
              - make: the target and every VARIABLE= must appear in the Makefile (never run);
              - wrappers (valgrind, timeout, env, ip netns exec NAME, sg-pty-ns --): the program they start is checked;
              - other programs (can-utils' log2asc, cantools, ...): not checked.
            A block's marker is an HTML comment on the line before its fence:
            <!-- check: help -->, <!-- check: run -->, <!-- check: exit=N -->, <!-- check: skip -->.

Usage: check_docs.py --source DIR --build DIR [--only links|paths|commands] [-v]
"""
import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

FENCE = re.compile(r'^(`{3,}|~{3,})\s*([\w+-]*)')
LINK = re.compile(r'!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+"[^"]*")?\s*\)')
REF_LINK_DEF = re.compile(r'^\s*\[[^\]]+\]:\s*(\S+)')
MARK = re.compile(r'<!--\s*check:\s*([^>]*?)\s*-->')

# Programs that are never run here: they need root, LCM, a bus, a serial port, or run long.
HELP_ONLY_PROGRAMS = {
    'softgrasp-hil', 'softgrasp-plant', 'softgrasp-bridge', 'softgrasp-canhub', 'softgrasp-candump',
    'softgrasp-canplayer', 'softgrasp_fw_posix', 'softgrasp-sim-bootloader', 'softgrasp-flash',
}
HELP_ONLY_SUBCOMMANDS = {'log', 'run'}          # softgrasp log / run: LCM and a hand
CHEAP_FLAGS = {'--help', '-h', '--version', '--list'}
SAFE_SHELL = {'mkdir', 'ls', 'cat', 'test', 'true', 'echo', 'head', 'tail', 'wc'}
WRAPPERS = {'valgrind', 'timeout', 'nice', 'env', 'sudo', 'time'}
SHELL_OPS = {'&&', '||', ';', '|', '&'}


class Check:
    def __init__(self, name):
        self.name, self.failures, self.notes = name, [], []

    def fail(self, where, msg):
        self.failures.append(f'{where}: {msg}')


def md_files(src):
    files = [os.path.join(src, 'README.md')]
    for root, dirs, names in os.walk(os.path.join(src, 'docs')):
        dirs.sort()
        files += [os.path.join(root, n) for n in sorted(names) if n.endswith('.md')]
    return [f for f in files if os.path.isfile(f)]


def split_blocks(text):
    """Yields ('prose', lineno, line) and ('code', lineno, lang, lines, marker) items."""
    lines = text.split('\n')
    i, out = 0, []
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m:
            fence, lang, start = m.group(1), m.group(2).lower(), i
            marker = ''
            for back in (i - 1, i - 2):
                if back >= 0 and MARK.search(lines[back]):
                    marker = MARK.search(lines[back]).group(1)
                    break
                if back >= 0 and lines[back].strip():
                    break
            body = []
            i += 1
            while i < len(lines) and not lines[i].startswith(fence[0] * len(fence)):
                body.append((i + 1, lines[i]))
                i += 1
            out.append(('code', start + 1, lang, body, marker))
            i += 1
            continue
        out.append(('prose', i + 1, lines[i]))
        i += 1
    return out


def strip_inline_code(line):
    return re.sub(r'(`+)(.+?)\1', ' ', line)


def github_slug(heading):
    t = heading.strip()
    t = re.sub(r'!?\[([^\]]*)\]\([^)]*\)', r'\1', t)      # links: their text
    t = re.sub(r'<[^>]+>', '', t)                          # html tags
    t = t.replace('`', '').lower()
    t = re.sub(r'[^\w\- ]', '', t)
    return t.replace(' ', '-')


def anchors_of(path, cache):
    if path not in cache:
        slugs, seen = set(), {}
        for item in split_blocks(open(path, encoding='utf-8').read()):
            if item[0] != 'prose':
                continue
            m = re.match(r'^(#{1,6})\s+(.*?)\s*#*\s*$', item[2])
            if not m:
                continue
            s = github_slug(m.group(2))
            n = seen.get(s, 0)
            seen[s] = n + 1
            slugs.add(s if n == 0 else f'{s}-{n}')
        for m in re.finditer(r'<a\s+(?:name|id)="([^"]+)"', open(path, encoding='utf-8').read()):
            slugs.add(m.group(1))
        cache[path] = slugs
    return cache[path]


def check_links(src, files, chk):
    cache = {}
    n = 0
    for f in files:
        rel = os.path.relpath(f, src)
        for item in split_blocks(open(f, encoding='utf-8').read()):
            if item[0] != 'prose':
                continue
            lineno, line = item[1], item[2]
            targets = [m.group(1) for m in LINK.finditer(strip_inline_code(line))]
            m = REF_LINK_DEF.match(line)
            if m:
                targets.append(m.group(1))
            for t in targets:
                n += 1
                where = f'{rel}:{lineno}'
                if re.match(r'^[a-z][a-z0-9+.-]*:', t):       # http:, https:, mailto:
                    continue
                path, _, anchor = t.partition('#')
                target = os.path.normpath(os.path.join(os.path.dirname(f), path)) if path else f
                if not (target == src or target.startswith(src + os.sep)):
                    chk.fail(where, f'link {t!r} leaves the repository')
                    continue
                if not os.path.exists(target):
                    chk.fail(where, f'link {t!r}: no such file {os.path.relpath(target, src)}')
                    continue
                if re.search(r'(^|/)reference/[^/]*\.md$', path):
                    chk.fail(where, f'link {t!r} to a reference/*.md file')
                if anchor:
                    if os.path.isdir(target) or not target.endswith('.md'):
                        chk.fail(where, f'link {t!r}: an anchor into a file that is not Markdown')
                    elif anchor not in anchors_of(target, cache):
                        chk.fail(where, f'link {t!r}: no heading with anchor #{anchor} in '
                                        f'{os.path.relpath(target, src)}')
    chk.notes.append(f'{n} links in {len(files)} files')


LOCAL_PATH = re.compile(r'(?<![\w.])/(?:work|home|root|Users)/[\w.-]')
HISTORY = re.compile(r'\b(?:issues?\s+#?\d+|this session|next issue|previous session)\b', re.I)
REFERENCE_MD = re.compile(r'(?<![\w/.-])reference/[\w.-]+\.md')


def check_paths(src, files, chk):
    for f in files:
        rel = os.path.relpath(f, src)
        for item in split_blocks(open(f, encoding='utf-8').read()):
            if item[0] == 'prose':
                pairs = [(item[1], item[2], False)]
            else:
                pairs = [(ln, l, True) for ln, l in item[3]]
            for lineno, line, in_code in pairs:
                where = f'{rel}:{lineno}'
                for m in LOCAL_PATH.finditer(line):
                    chk.fail(where, f'machine-local path {line[m.start():m.start() + 30]!r}')
                if not in_code and re.search(r'(?<![\w.$}])/tmp/', strip_inline_code(line)):
                    chk.fail(where, '/tmp/ path in prose (put it in code, as an example)')
                for m in REFERENCE_MD.finditer(line):
                    chk.fail(where, f'cites {m.group(0)}, which is not in the repository')
                for m in HISTORY.finditer(line):
                    chk.fail(where, f'development history in the user docs: {m.group(0)!r}')


# ---------------------------------------------------------------------------------------------
# commands

def logical_lines(body, lang):
    """Joins backslash continuations and indented lines; drops comments and blank lines; console: '$ ' lines only."""
    out, cur, start = [], '', None
    for lineno, raw in body:
        line = raw
        if lang == 'console':
            if cur == '':
                if not line.startswith('$ '):
                    continue
                line = line[2:]
        if cur == '' and out and line[:1] in (' ', '\t') and line.strip():
            # an indented line continues a synopsis written over several lines
            start, prev = out.pop()
            cur = prev + ' '
        if start is None:
            start = lineno
        if line.rstrip().endswith('\\'):
            cur += line.rstrip()[:-1] + ' '
            continue
        cur += line
        if cur.strip():
            out.append((start, cur.strip()))
        cur, start = '', None
    if cur.strip():
        out.append((start, cur.strip()))
    return out


def protect_brackets(cmd):
    """In a synopsis, '|' inside [...] separates alternatives, it is no pipe."""
    out, depth = [], 0
    for ch in cmd:
        depth += (ch == '[') - (ch == ']')
        out.append('\u00a6' if ch == '|' and depth > 0 else ch)
    return ''.join(out)


def tokenize(cmd):
    lex = shlex.shlex(protect_brackets(cmd), posix=True, punctuation_chars=';&|<>')
    lex.whitespace_split = True
    lex.commenters = '#'
    try:
        return list(lex)
    except ValueError as e:
        raise ValueError(f'cannot parse: {e}')


def split_pipeline(tokens):
    """[[tokens of one simple command], ...] and whether the line backgrounds anything."""
    cmds, cur, background = [], [], False
    skip_next = False
    for t in tokens:
        if skip_next:                       # the file after a redirection
            skip_next = False
            continue
        if t in ('<', '>', '>>', '2>', '&>'):
            skip_next = True
            continue
        if t in SHELL_OPS or set(t) <= set(';&|') and t:
            if t == '&':
                background = True
            if cur:
                cmds.append(cur)
            cur = []
            continue
        cur.append(t)
    if cur:
        cmds.append(cur)
    return cmds, background


def option_names(args):
    names = []
    for a in args:
        for piece in re.split(r'[\[\]|\u00a6]', a):
            m = re.match(r'^(--?[A-Za-z][\w-]*)', piece)
            if m and m.group(1) not in ('-', '--'):
                names.append(m.group(1))
    return names


PLACEHOLDER = re.compile(r'^(?:[A-Z][A-Z0-9_]*(?:\.[a-z]+)?|[A-Z]+(?:,[A-Z]+)+|/dev/pts/N)$')


def is_synopsis(args):
    for a in args:
        if '[' in a or ']' in a:
            return True
        for piece in re.split(r'[=,:]', a):
            if piece and PLACEHOLDER.match(piece) and piece not in ('A', 'B'):
                return True
    return False


class Runner:
    def __init__(self, src, build, verbose):
        self.src, self.build, self.verbose = src, build, verbose
        self.scratch = tempfile.mkdtemp(prefix='softgrasp-docs-')
        shutil.copytree(os.path.join(src, 'examples'), os.path.join(self.scratch, 'examples'),
                        symlinks=True)
        for name in os.listdir(src):
            if name in ('examples', 'build', '.git') or name.startswith('build-'):
                continue
            os.symlink(os.path.join(src, name), os.path.join(self.scratch, name))
        os.mkdir(os.path.join(self.scratch, 'build'))
        for name in os.listdir(build):
            p = os.path.join(build, name)
            if os.path.isdir(p) and name not in ('demo', 'hil', 'CMakeFiles'):
                os.symlink(p, os.path.join(self.scratch, 'build', name))
        self.bin = os.path.join(build, 'bin')
        self.env = dict(os.environ)
        self.env['PATH'] = os.path.join(self.scratch, 'build', 'bin') + os.pathsep + self.env.get('PATH', '')
        self.env.update(MPLBACKEND='Agg', PYTHONDONTWRITEBYTECODE='1',
                        SOFTGRASP_CAN_DIR=os.path.join(self.scratch, 'can'),
                        SOFTGRASP_BUILD=os.path.join(self.scratch, 'build'))
        self.help_cache = {}
        self.make_text = open(os.path.join(src, 'Makefile'), encoding='utf-8').read()
        self.make_targets = set(re.findall(r'^([A-Za-z][\w.-]*)\s*:(?!=)', self.make_text, re.M))
        self.ran = self.helped = self.made = self.external = 0
        self.seconds = 0.0

    def close(self):
        shutil.rmtree(self.scratch, ignore_errors=True)

    def program_path(self, prog):
        """The file a command's program names, or None when it is not the project's."""
        if '/' not in prog:
            p = os.path.join(self.bin, prog)
            return p if prog.startswith('softgrasp') and os.path.exists(p) else None
        p = os.path.join(self.scratch, prog)
        if os.path.exists(p) and os.path.realpath(p).startswith(
                (os.path.realpath(self.src) + os.sep, os.path.realpath(self.build) + os.sep)):
            return p
        return None

    def help_text(self, argv_prefix):
        key = tuple(argv_prefix)
        if key not in self.help_cache:
            try:
                r = subprocess.run(list(argv_prefix) + ['--help'], cwd=self.scratch, env=self.env,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, timeout=60)
                self.help_cache[key] = (r.returncode, r.stdout.decode('utf-8', 'replace'))
            except (OSError, subprocess.TimeoutExpired) as e:
                self.help_cache[key] = (-1, str(e))
        return self.help_cache[key]

    def command_prefix(self, words):
        """(argv prefix whose --help documents the options, the remaining arguments, display)."""
        i = 0
        prog = words[0]
        interp = []
        if re.search(r'(^|/)python3?$', prog):
            interp = [prog]
            rest = words[1:]
            while rest and rest[0].startswith('-'):
                interp.append(rest[0])
                rest = rest[1:]
            if rest and rest[0] == '-m':
                return None, words, prog
            if not rest:
                return None, words, prog
            prog, words = rest[0], rest
            interp = [sys.executable if interp[0].startswith('/usr/bin/python') else interp[0]] + interp[1:]
        path = self.program_path(prog)
        if path is None:
            return None, words, prog
        base = os.path.basename(prog)
        prefix = interp + [path]
        i = 1
        # softgrasp SUBCOMMAND [SUBSUBCOMMAND]: the --help of the deepest one named
        if base == 'softgrasp':
            while i < len(words) and re.match(r'^[a-z][a-z0-9]*$', words[i]):
                rc, text = self.help_text(prefix + [words[i]])
                if rc != 0:
                    break
                prefix.append(words[i])
                i += 1
        return prefix, words[i:], ' '.join([base] + prefix[len(interp) + 1:])

    def classify(self, display, args, background, marker):
        if 'help' in marker:
            return 'help'
        if 'run' in marker:
            return 'run'
        names = display.split()
        prog, subs = names[0], names[1:]
        if set(args) & CHEAP_FLAGS and not background and not is_synopsis(args):
            return 'run'
        if background or is_synopsis(args) or '--publish' in args:
            return 'help'
        if prog in HELP_ONLY_PROGRAMS or prog.endswith('.sh'):
            return 'help'
        if prog == 'softgrasp' and subs and subs[0] in HELP_ONLY_SUBCOMMANDS:
            return 'help'
        return 'run'

    def check_help(self, chk, where, prefix, args, display):
        opts = option_names(args)
        self.helped += 1
        if prefix[-1].endswith('.sh'):         # a shell script: never started here
            rc, text = 1, ''
        else:
            rc, text = self.help_text(prefix)
        source = None
        if rc != 0:
            # A script without --help: its options must at least appear in its source.
            path = [p for p in prefix if os.path.exists(p)]
            if path and not opts:
                return
            if path:
                try:
                    source = open(path[-1], encoding='utf-8', errors='replace').read()
                except OSError:
                    source = None
            if source is None:
                chk.fail(where, f'`{display} --help` exited {rc}: {text.strip()[:200]}')
                return
            text = source
        for o in opts:
            if not re.search(r'(?<![\w-])' + re.escape(o) + r'(?![\w-])', text):
                chk.fail(where, f'`{display}`: option {o} is not in its --help')

    def check_make(self, chk, where, words):
        self.made += 1
        for w in words[1:]:
            if '=' in w:
                var = w.split('=', 1)[0]
                if not re.search(r'\b' + re.escape(var) + r'\b', self.make_text):
                    chk.fail(where, f'make: variable {var} is not used by the Makefile')
            elif w.startswith('-'):
                continue
            elif w not in self.make_targets:
                chk.fail(where, f'make: no target {w!r} in the Makefile')

    def run_line(self, chk, where, line, expect):
        self.ran += 1
        t0 = time.monotonic()
        try:
            r = subprocess.run(['bash', '-c', 'set -o pipefail; ' + line], cwd=self.scratch,
                               env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               stdin=subprocess.DEVNULL, timeout=180)
            rc, out = r.returncode, r.stdout.decode('utf-8', 'replace')
        except subprocess.TimeoutExpired:
            rc, out = 'timeout', ''
        dt = time.monotonic() - t0
        self.seconds += dt
        if self.verbose:
            print(f'  ran ({dt:.1f} s, exit {rc}): {line}')
        if rc != expect:
            tail = '\n      '.join(out.strip().split('\n')[-6:])
            chk.fail(where, f'`{line}` exited {rc}, expected {expect}:\n      {tail}')

    def check_line(self, chk, where, line, marker):
        m = re.search(r'exit=(\d+)', marker)
        expect = int(m.group(1)) if m else 0
        try:
            tokens = tokenize(line)
        except ValueError as e:
            chk.fail(where, str(e))
            return
        cmds, background = split_pipeline(tokens)
        if not cmds:
            return
        decisions = []
        for words in cmds:
            while words and re.match(r'^[A-Z_][A-Z0-9_]*=', words[0]):     # env assignments
                words = words[1:]
            while words and words[0] in WRAPPERS:
                words = words[1:]
                while words and words[0].startswith('-'):
                    words = words[1:]
            if words[:3] == ['ip', 'netns', 'exec'] and len(words) > 4:
                words = words[4:]                            # ip netns exec NAME PROGRAM ...
            if not words:
                continue
            if '--' in words and self.program_path(words[0]) and \
                    not os.path.basename(words[0]).startswith('softgrasp'):
                words = words[words.index('--') + 1:]        # sg-pty-ns -- PROGRAM ...
            if words[0] == 'make':
                self.check_make(chk, where, words)
                decisions.append('make')
                continue
            prefix, args, display = self.command_prefix(words)
            if prefix is None:
                if words[0] in SAFE_SHELL:
                    decisions.append('run')
                    continue
                self.external += 1              # not the project's program: not checked
                decisions.append('external')
                if self.verbose:
                    print(f'  external, not run: {" ".join(words)}')
                continue
            kind = self.classify(display, args, background, marker)
            if kind == 'help' or 'skip' in marker:
                self.check_help(chk, where, prefix, args, display)
                if self.verbose:
                    print(f'  --help checked: {display} {" ".join(option_names(args))}')
            decisions.append(kind)
        if 'skip' in marker:
            return
        if decisions and all(d == 'run' for d in decisions):
            self.run_line(chk, where, line, expect)


def check_commands(src, build, files, chk, verbose):
    if not os.path.isdir(os.path.join(build, 'bin')):
        chk.fail(build, 'no bin/ directory: build the project first')
        return
    runner = Runner(src, build, verbose)
    try:
        for f in files:
            rel = os.path.relpath(f, src)
            for item in split_blocks(open(f, encoding='utf-8').read()):
                if item[0] != 'code' or item[2] not in ('sh', 'bash', 'console', 'shell'):
                    continue
                _, start, lang, body, marker = item
                for lineno, line in logical_lines(body, lang):
                    runner.check_line(chk, f'{rel}:{lineno}', line, marker)
    finally:
        runner.close()
    chk.notes.append(f'{runner.ran} commands run ({runner.seconds:.1f} s), {runner.helped} checked '
                     f'against --help, {runner.made} make lines, {runner.external} external')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--source', required=True)
    ap.add_argument('--build', required=True)
    ap.add_argument('--only', choices=['links', 'paths', 'commands'])
    ap.add_argument('-v', '--verbose', action='store_true')
    a = ap.parse_args()
    src, build = os.path.realpath(a.source), os.path.realpath(a.build)
    files = md_files(src)
    checks = []
    print('[==========] Running 3 test(s).' if not a.only else '[==========] Running 1 test(s).')
    for name, fn in (('links', lambda c: check_links(src, files, c)),
                     ('paths', lambda c: check_paths(src, files, c)),
                     ('commands', lambda c: check_commands(src, build, files, c, a.verbose))):
        if a.only and a.only != name:
            continue
        c = Check('docs_' + name)
        print(f'[ RUN      ] {c.name}')
        t0 = time.monotonic()
        try:
            fn(c)
        except Exception as e:  # a bug of the checker is a failure, never a pass
            c.fail('check_docs.py', f'internal error: {type(e).__name__}: {e}')
        for n in c.notes:
            print(f'    {n}')
        for msg in c.failures:
            print(f'    {msg}')
        ms = int((time.monotonic() - t0) * 1000)
        print(f'[  FAILED  ] {c.name} ({ms} ms)' if c.failures else f'[       OK ] {c.name} ({ms} ms)')
        checks.append(c)
    failed = [c for c in checks if c.failures]
    print(f'[==========] {len(checks)} test(s) run.')
    print(f'[  PASSED  ] {len(checks) - len(failed)} test(s).')
    if failed:
        print(f'[  FAILED  ] {len(failed)} test(s), listed below:')
        for c in failed:
            print(f'[  FAILED  ] {c.name}')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
