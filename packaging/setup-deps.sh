#!/usr/bin/env bash
# Install everything ARCHI needs to build and test on a fresh Debian 12
# (bookworm) machine. Safe to run again: each step checks first and a second
# run finishes in a couple of seconds.
#
#   bash packaging/setup-deps.sh
#
# Environment:
#   ARCHI_SKIP_APT=1       do not run apt-get on the system (packages assumed)
#   ARCHI_DEBIAN_MIRROR=U  Debian archive to fetch the Qwt source from
#                          (default: read from this machine's apt sources)
#
# Qwt 6.3 for Qt6 is the awkward part: bookworm ships Qwt for Qt5 only, so
# unless the distribution has libqwt-qt6-dev we build Debian unstable's
# upstream tarball into /usr/local/qwt-6.3.0 (where cmake/FindQwt.cmake looks).
set -Eeuo pipefail

readonly QWT_VERSION=6.3.0
readonly QWT_PREFIX=/usr/local/qwt-${QWT_VERSION}
readonly QWT_TARBALL=qwt_${QWT_VERSION}.orig.tar.bz2
# Pinned because the tarball may come from a plain HTTP fetch with no apt
# signature behind it; a Debian orig tarball never changes for a version.
readonly QWT_SHA256=dcb085896c28aaec5518cbc08c0ee2b4e60ada7ac929d82639f6189851a6129a

APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  qt6-base-dev qt6-base-dev-tools qmake6 libgl-dev
  libeigen3-dev libboost-dev libboost-program-options-dev libtomlplusplus-dev nlohmann-json3-dev
  libcomedi-dev
  libgtest-dev libgmock-dev libbenchmark-dev libglpk-dev
  xvfb xauth x11-apps imagemagick rt-tests
  lintian dpkg-dev fakeroot help2man clang libclang-rt-14-dev clang-format clang-tidy
  bzip2 ca-certificates
)

# All command output goes to one log, shown only when something fails, so a
# normal run prints just one line per step.
LOG=$(mktemp "${TMPDIR:-/tmp}/archi-setup-deps.XXXXXX.log")
WORK=""
KEEP_LOG=0

say()  { printf '[setup-deps] %s\n' "$*"; }
fail() {
  trap - ERR
  printf '[setup-deps] ERROR: %s\n' "$*" >&2
  if [[ -s $LOG ]]; then
    printf '[setup-deps] ---- last lines of %s ----\n' "$LOG" >&2
    tail -n 40 "$LOG" >&2
  fi
  KEEP_LOG=1
  exit 1
}
cleanup() {
  [[ -n $WORK ]] && rm -rf "$WORK"
  [[ $KEEP_LOG == 1 ]] || rm -f "$LOG"
}
trap cleanup EXIT
trap 'fail "unexpected failure at line $LINENO: $BASH_COMMAND"' ERR

# run DESCRIPTION CMD...: run quietly, abort with the log tail if it fails.
run() {
  local what=$1 rc=0; shift
  printf '\n### %s\n### $ %s\n' "$what" "$*" >>"$LOG"
  "$@" >>"$LOG" 2>&1 </dev/null || rc=$?
  [[ $rc == 0 ]] || fail "$what failed (exit $rc)"
}

is_installed() {
  [[ $(dpkg-query -W -f='${db:Status-Abbrev}' "$1" 2>/dev/null) == ii* ]]
}

apt_install() {
  # A lock timeout, because a fresh VM often has apt busy for a minute.
  DEBIAN_FRONTEND=noninteractive apt-get -q -y --no-install-recommends \
    -o DPkg::Lock::Timeout=300 install "$@"
}

if [[ $EUID -ne 0 ]]; then
  command -v sudo >/dev/null || fail "must run as root (and sudo is not installed)"
  say "re-running as root via sudo"
  exec sudo --preserve-env=ARCHI_SKIP_APT,ARCHI_DEBIAN_MIRROR,TMPDIR bash "$0" "$@"
fi
# shellcheck source=/dev/null
[[ -r /etc/os-release ]] && . /etc/os-release
CODENAME=${VERSION_CODENAME:-bookworm}
START=$SECONDS

# ---------------------------------------------------------------- apt ------
# One dpkg-query for the whole list keeps the already-installed case quick.
installed=$(dpkg-query -W -f='${db:Status-Abbrev} ${Package}\n' "${APT_PACKAGES[@]}" 2>/dev/null |
            awk '$1 == "ii" {print $2}' || true)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  grep -qxF "$p" <<<"$installed" || missing+=("$p")
done

if [[ ${ARCHI_SKIP_APT:-0} == 1 ]]; then
  say "apt: skipped (ARCHI_SKIP_APT=1; ${#missing[@]} listed package(s) not installed)"
elif (( ${#missing[@]} == 0 )); then
  say "apt: all ${#APT_PACKAGES[@]} packages already installed"
else
  say "apt: updating package lists"
  run "apt-get update" apt-get -q -o DPkg::Lock::Timeout=300 update
  say "apt: installing ${#missing[@]} package(s): ${missing[*]}"
  run "apt-get install" apt_install "${missing[@]}"
fi

# ---------------------------------------------------------------- Qwt ------
qwt_built() {
  [[ -f $QWT_PREFIX/include/qwt_plot.h ]] && compgen -G "$QWT_PREFIX/lib/libqwt.so*" >/dev/null
}

distro_has_qwt_qt6() {
  local cand
  cand=$(apt-cache policy libqwt-qt6-dev 2>/dev/null | awk '/Candidate:/ {print $2}')
  [[ -n $cand && $cand != "(none)" ]]
}

# Prints the URI of the apt source that serves suite $1 itself (the main
# archive, not -security/-updates), from one-line and deb822 source files.
find_debian_mirror() {
  local codename=$1 f
  local files=()
  shopt -s nullglob
  [[ -f /etc/apt/sources.list ]] && files+=(/etc/apt/sources.list)
  files+=(/etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources)
  shopt -u nullglob
  for f in "${files[@]}"; do
    if [[ $f == *.sources ]]; then
      awk -v want="$codename" '
        function flush() {
          if (types ~ /(^| )deb( |$)/ && (" " suites " ") ~ (" " want " ") && tolower(enabled) != "no") {
            n = split(uris, u, " ")
            for (i = 1; i <= n; i++) print u[i]
          }
          types = suites = uris = enabled = ""
        }
        /^[ \t]*#/ { next }
        /^[ \t]*$/ { flush(); next }
        {
          key = tolower($1); $1 = ""; sub(/^[ \t]+/, "")
          if (key == "types:") types = $0
          else if (key == "suites:") suites = $0
          else if (key == "uris:") uris = $0
          else if (key == "enabled:") enabled = $0
        }
        END { flush() }' "$f"
    else
      # deb [options] URI suite component...
      awk -v want="$codename" '
        $1 == "deb" {
          i = 2
          if ($i ~ /^\[/) { while (i <= NF && $i !~ /\]$/) i++; i++ }
          if ($(i + 1) == want) print $i
        }' "$f"
    fi
  done | grep -E '^https?://' | sed 's:/*$::' | head -n1 || true
}

# Gets the Qwt orig tarball into the current directory, via a private apt
# configuration so the system's sources and lists are left untouched.
fetch_qwt_tarball() {
  local mirror=$1 apt_dir=$WORK/apt
  mkdir -p "$apt_dir"/lists/partial "$apt_dir"/cache/archives/partial
  local signed=""
  [[ -f /usr/share/keyrings/debian-archive-keyring.gpg ]] &&
    signed="[signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] "
  printf 'deb-src %s%s unstable main\n' "$signed" "$mirror" >"$apt_dir/sources.list"
  local opts=(
    -q
    -o Dir::Etc::sourcelist="$apt_dir/sources.list"
    -o Dir::Etc::sourceparts=-
    -o Dir::State::Lists="$apt_dir/lists"
    -o Dir::Cache="$apt_dir/cache"
  )
  # Failures here are not fatal: the .dsc/.debian.tar.xz are often missing
  # from the mirror while the orig tarball (all we need) is there, and if
  # apt gets nothing the direct pool download below still may.
  printf '\n### private apt-get update + source -d qwt\n' >>"$LOG"
  apt-get "${opts[@]}" update >>"$LOG" 2>&1 </dev/null || true
  apt-get "${opts[@]}" source --download-only qwt >>"$LOG" 2>&1 </dev/null || true
  [[ -s $QWT_TARBALL ]] && return 0

  local url=$mirror/pool/main/q/qwt/$QWT_TARBALL
  say "qwt: apt-get source got no tarball, fetching $url"
  printf '\n### direct download %s\n' "$url" >>"$LOG"
  if [[ -x /usr/lib/apt/apt-helper ]] &&
     /usr/lib/apt/apt-helper download-file "$url" "$PWD/$QWT_TARBALL" "SHA256:$QWT_SHA256" >>"$LOG" 2>&1; then
    return 0
  elif command -v curl >/dev/null && curl -fsSL -o "$QWT_TARBALL" "$url" >>"$LOG" 2>&1; then
    return 0
  elif command -v wget >/dev/null && wget -q -O "$QWT_TARBALL" "$url" >>"$LOG" 2>&1; then
    return 0
  elif command -v python3 >/dev/null &&
       python3 -c 'import sys, urllib.request; urllib.request.urlretrieve(sys.argv[1], sys.argv[2])' \
         "$url" "$QWT_TARBALL" >>"$LOG" 2>&1; then
    return 0
  fi
  fail "could not download $QWT_TARBALL (tried apt-get source and $url)"
}

# Trims qwtconfig.pri to what ARCHI uses: the plot and widgets library,
# installed under our prefix. The designer plugin, examples, tests and
# playground only cost build time; the .pc file Qwt writes names Qt5 modules
# even for a Qt6 build, so it is turned off too.
configure_qwt() {
  local pri=qwtconfig.pri mod mkspecs
  sed -i -E "s|^([[:space:]]*QWT_INSTALL_PREFIX[[:space:]]*=).*|\1 $QWT_PREFIX|" "$pri"

  local off=(QwtDesigner QwtExamples QwtPlayground QwtTests QwtPolar QwtPkgConfig)
  # Qwt compiles its SVG/OpenGL sources whenever these are on, even if the
  # Qt module is absent, so follow what this Qt actually has.
  mkspecs=$(qmake6 -query QT_INSTALL_ARCHDATA)/mkspecs/modules
  [[ -f $mkspecs/qt_lib_svg.pri ]] || off+=(QwtSvg)
  [[ -f $mkspecs/qt_lib_opengl.pri && -f $mkspecs/qt_lib_openglwidgets.pri ]] || off+=(QwtOpenGL)

  for mod in "${off[@]}"; do
    sed -i -E "s|^([[:space:]]*QWT_CONFIG[[:space:]]*\+=[[:space:]]*${mod}[[:space:]]*)$|#\1|" "$pri"
  done
  # Fail loudly if a future qwtconfig.pri no longer matches the patterns.
  grep -qE "^[[:space:]]*QWT_INSTALL_PREFIX[[:space:]]*=[[:space:]]*$QWT_PREFIX\$" "$pri" ||
    fail "could not set QWT_INSTALL_PREFIX in $pri"
  for mod in "${off[@]}"; do
    ! grep -qE "^[[:space:]]*QWT_CONFIG[[:space:]]*\+=[[:space:]]*${mod}[[:space:]]*$" "$pri" ||
      fail "could not switch off $mod in $pri"
  done
  say "qwt: configured (off: ${off[*]})"
}

build_qwt() {
  command -v qmake6 >/dev/null || fail "qmake6 not found: install qt6-base-dev-tools and qmake6 first"
  local mirror=${ARCHI_DEBIAN_MIRROR:-}
  [[ -n $mirror ]] || mirror=$(find_debian_mirror "$CODENAME")
  [[ -n $mirror ]] || fail "no Debian archive for suite '$CODENAME' in /etc/apt/sources.list{,.d}; set ARCHI_DEBIAN_MIRROR"
  mirror=${mirror%/}

  WORK=$(mktemp -d "${TMPDIR:-/tmp}/archi-qwt.XXXXXX")
  chmod 755 "$WORK"   # apt's _apt download user needs to reach it
  cd "$WORK"
  say "qwt: fetching source ${QWT_VERSION} from Debian unstable at $mirror"
  fetch_qwt_tarball "$mirror"
  echo "$QWT_SHA256  $QWT_TARBALL" | sha256sum -c --quiet - >>"$LOG" 2>&1 ||
    fail "$QWT_TARBALL checksum mismatch"

  run "unpack $QWT_TARBALL" tar --no-same-owner -xjf "$QWT_TARBALL"
  cd "qwt-$QWT_VERSION"
  configure_qwt

  local t0=$SECONDS jobs spec=()
  jobs=$(nproc)
  # clang, as the CI build uses (installed above): 12 % less compile time than GCC 12 here.
  command -v clang++ >/dev/null && spec=(-spec linux-clang)
  say "qwt: building with $jobs job(s)${spec:+ and clang} (takes a few minutes)"
  run "qmake6 qwt.pro" qmake6 "${spec[@]}" qwt.pro
  run "make" make -j"$jobs"
  say "qwt: installing to $QWT_PREFIX"
  run "make install" make install
  qwt_built || fail "make install finished but $QWT_PREFIX has no libqwt.so / qwt_plot.h"
  say "qwt: built and installed in $((SECONDS - t0)) s"
  cd /
}

# Registers the library with the dynamic loader; binaries also get an RPATH
# from FindQwt, this covers tools run without one.
register_qwt_libdir() {
  local conf=/etc/ld.so.conf.d/qwt-${QWT_VERSION}.conf
  if [[ $(cat "$conf" 2>/dev/null) != "$QWT_PREFIX/lib" ]]; then
    echo "$QWT_PREFIX/lib" >"$conf"
    run ldconfig ldconfig
  elif ! ldconfig -p | grep -F "$QWT_PREFIX/lib/libqwt.so" >/dev/null; then
    run ldconfig ldconfig
  fi
}

QWT_WHERE=""
if is_installed libqwt-qt6-dev; then
  say "qwt: libqwt-qt6-dev already installed"
  QWT_WHERE="libqwt-qt6-dev (system package)"
elif [[ ${ARCHI_SKIP_APT:-0} != 1 ]] && distro_has_qwt_qt6; then
  say "qwt: installing libqwt-qt6-dev from the distribution"
  run "apt-get install libqwt-qt6-dev" apt_install libqwt-qt6-dev
  QWT_WHERE="libqwt-qt6-dev (system package)"
elif qwt_built; then
  say "qwt: already built in $QWT_PREFIX"
  register_qwt_libdir
  QWT_WHERE=$QWT_PREFIX
else
  build_qwt
  register_qwt_libdir
  QWT_WHERE=$QWT_PREFIX
fi

# ------------------------------------------------------------- summary -----
qt_version=$(qmake6 -query QT_VERSION 2>/dev/null || echo "not found")
qwt_version=""
for h in "$QWT_PREFIX"/include/qwt_global.h /usr/include/qwt*/qwt_global.h; do
  if [[ -f $h ]]; then
    qwt_version=$(sed -nE 's/^#define QWT_VERSION_STR[[:space:]]+"([^"]+)".*/\1/p' "$h")
    break
  fi
done
say "done in $((SECONDS - START)) s"
say "  Qt      ${qt_version} (qmake6 $(command -v qmake6 || echo missing))"
say "  Qwt     ${qwt_version:-?} in ${QWT_WHERE}"
say "  cmake   $(cmake --version 2>/dev/null | head -n1 | awk '{print $3}'), ninja $(ninja --version 2>/dev/null || echo missing)"
say "  g++     $(g++ -dumpfullversion 2>/dev/null || echo missing), clang $(clang -dumpversion 2>/dev/null || echo missing)"
