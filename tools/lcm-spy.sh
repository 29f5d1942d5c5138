#!/usr/bin/env bash
# lcm-spy with softgrasp's message types: builds a jar of the Java classes of lcm_types/*.lcm
# (lcm-gen -j, javac, jar) and starts LCM's spy with it on the class path. Launches
# lcm.spy.Spy with java directly: Debian's lcm-spy script passes a JVM flag that OpenJDK 17
# rejects (Debian 12's liblcm-bin 1.3.1).
#   tools/lcm-spy.sh [--lcm-url URL] [--build-only] [--print-classpath] [SPY ARGS...]
#   default URL udpm://239.255.76.67:7667?ttl=0; the jar goes to $SOFTGRASP_BUILD (default build)/lcm-spy/
#   --print-classpath builds the jar and prints the class path the spy runs with, nothing else.
# Needs lcm.jar (Debian: liblcm-java), jchart2d.jar for the spy's charts (Debian:
# libjchart2d-java; without it a chart fails with NoClassDefFoundError; `make deps` installs
# both) and a JDK (javac, jar; Debian: default-jdk-headless); when one is missing it says what
# to install and exits 2. LCM_JAR and JCHART2D_JAR name other copies.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${SOFTGRASP_BUILD:-$here/build}/lcm-spy"
url="udpm://239.255.76.67:7667?ttl=0"
build_only=0
print_cp=0
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --lcm-url) url="$2"; shift 2 ;;
    --lcm-url=*) url="${1#--lcm-url=}"; shift ;;
    --build-only) build_only=1; shift ;;
    --print-classpath) print_cp=1; shift ;;
    *) args+=("$1"); shift ;;
  esac
done

lcm_jar=""
for j in "${LCM_JAR:-}" /usr/share/java/lcm.jar /usr/local/share/java/lcm.jar; do
  if [ -n "$j" ] && [ -f "$j" ]; then lcm_jar="$j"; break; fi
done
chart_jar=""
for j in "${JCHART2D_JAR:-}" /usr/share/java/jchart2d.jar /usr/local/share/java/jchart2d.jar; do
  if [ -n "$j" ] && [ -f "$j" ]; then chart_jar="$j"; break; fi
done
missing=()
[ -n "$lcm_jar" ] || missing+=("lcm.jar (apt-get install liblcm-java, or set LCM_JAR=/path/to/lcm.jar)")
[ -n "$chart_jar" ] || missing+=("jchart2d.jar, the spy's charts (apt-get install libjchart2d-java, or set JCHART2D_JAR=/path/to/jchart2d.jar)")
command -v lcm-gen >/dev/null || missing+=("lcm-gen (apt-get install liblcm-bin)")
command -v javac >/dev/null || missing+=("javac (apt-get install default-jdk-headless)")
command -v jar >/dev/null || missing+=("jar (apt-get install default-jdk-headless)")
command -v java >/dev/null || missing+=("java (apt-get install default-jre-headless)")
if [ ${#missing[@]} -gt 0 ]; then
  echo "lcm-spy.sh: cannot build the spy's type jar; missing:" >&2
  for m in "${missing[@]}"; do echo "  - $m" >&2; done
  echo "lcm-spy.sh: (softgrasp itself does not need Java: these are for lcm-spy only)" >&2
  exit 2
fi

types_jar="$out/softgrasp_types.jar"
lcm_files=("$here"/lcm_types/*.lcm)
stale=1
if [ -f "$types_jar" ]; then
  stale=0
  for f in "${lcm_files[@]}"; do [ "$f" -nt "$types_jar" ] && stale=1; done
fi
if [ $stale -eq 1 ]; then
  rm -rf "$out/java" "$out/classes"
  mkdir -p "$out/java" "$out/classes"
  lcm-gen -j --jpath "$out/java" "${lcm_files[@]}"
  mapfile -t sources < <(find "$out/java" -name '*.java')
  javac -nowarn -cp "$lcm_jar" -d "$out/classes" "${sources[@]}"
  jar cf "$types_jar.tmp" -C "$out/classes" .
  mv "$types_jar.tmp" "$types_jar"
  echo "lcm-spy.sh: built $types_jar (${#lcm_files[@]} types)" >&2
fi
classpath="$lcm_jar:$chart_jar:$types_jar"
if [ $print_cp -eq 1 ]; then echo "$classpath"; exit 0; fi
[ $build_only -eq 1 ] && exit 0
exec java -cp "$classpath" lcm.spy.Spy --lcm-url="$url" "${args[@]+"${args[@]}"}"
