#!/usr/bin/env bash
# Build the Debian packages from a configured build folder and check them as a packager
# would: lintian without errors, the contents a machine needs, and an installed core that
# starts with the simulated plant, as its unprivileged user, and answers `archi-ctl status`.
#
#   packaging/check-debs.sh [BUILD_DIR]     (default build/ci; run as root: it installs the
#                                            packages with dpkg -i and purges them after)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/ci}
say() { printf '[debs] %s\n' "$*"; }
fail() { printf '[debs] FAILED: %s\n' "$*" >&2; exit 1; }

say "cpack in $build"
rm -f "$build"/archi-*.deb
(cd "$build" && cpack -G DEB >/dev/null) || fail "cpack"
rtcore=$(ls "$build"/archi-rtcore_*.deb) console=$(ls "$build"/archi-console_*.deb)

say "lintian"
lintian --tag-display-limit 0 --fail-on error "$rtcore" "$console" 2>&1 | grep -v 'root privileges' || true
lintian --fail-on error "$rtcore" "$console" >/dev/null 2>&1 || fail "lintian reports errors"

say "contents"
need() { dpkg-deb -c "$1" | awk '{print $6}' | grep -qx "./$2" || fail "$(basename "$1") lacks /$2"; }
for f in usr/bin/archi-rtcore usr/bin/archi-ctl usr/bin/archi-sim etc/archi/archi.toml \
         usr/libexec/archi/archi-rtcore-comedi-sim \
         usr/lib/systemd/system/archi-rtcore.service usr/lib/sysusers.d/archi.conf \
         usr/share/man/man1/archi-rtcore.1.gz; do need "$rtcore" "$f"; done
for f in usr/bin/archi-console usr/share/applications/archi-console.desktop \
         usr/share/archi/programs/paper-move.ngc usr/share/icons/hicolor/scalable/apps/archi-console.svg; do
  need "$console" "$f"
done
dpkg-deb -f "$console" Depends | grep -q 'archi-rtcore' || fail "archi-console does not depend on archi-rtcore"

[[ $EUID == 0 ]] || { say "not root: install test skipped"; exit 0; }
cleanup() {
  [[ -n ${core_pid:-} ]] && kill "$core_pid" 2>/dev/null || true
  dpkg --purge archi-console archi-rtcore >/dev/null 2>&1 || true
}
trap cleanup EXIT
say "dpkg -i"
DEBIAN_FRONTEND=noninteractive apt-get install -y -q "./$rtcore" "./$console" >/dev/null 2>&1 ||
  fail "the packages do not install (apt-get install ./*.deb)"
getent group archi >/dev/null || fail "postinst did not create the archi group"
getent passwd archi-rtcore >/dev/null || fail "postinst did not create the archi-rtcore user"
/usr/bin/archi-console --help >/dev/null 2>&1 || fail "installed archi-console --help"

# What the systemd unit grants (CAP_SYS_NICE and CAP_IPC_LOCK as ambient capabilities of an
# unprivileged user), given the same way here, since a CI container has no systemd to start it.
shm=archi-pkgtest-$$
say "installed archi-rtcore as user archi-rtcore"
setpriv --reuid=archi-rtcore --regid=archi --clear-groups \
  --inh-caps=+sys_nice,+ipc_lock --ambient-caps=+sys_nice,+ipc_lock \
  sh -c "umask 0007; exec /usr/bin/archi-rtcore --config /etc/archi/archi.toml --plant sim --shm-name $shm --duration 20" \
  >/tmp/archi-pkgtest.log 2>&1 &
core_pid=$!
# The core holds the abstract socket @archi-rtcore/NAME (nothing in /dev/shm).
for _ in $(seq 50); do grep -q "@archi-rtcore/$shm\$" /proc/net/unix && break; sleep 0.1; done
sleep 0.5
/usr/bin/archi-ctl --shm-name "$shm" status || { cat /tmp/archi-pkgtest.log; fail "archi-ctl status"; }
# Members of archi are served, anyone else is refused with the group to join.
setpriv --reuid=nobody --regid=archi --init-groups /usr/bin/archi-ctl --shm-name "$shm" status >/dev/null ||
  fail "a member of archi is refused"
out=$(setpriv --reuid=nobody --regid=nogroup --clear-groups /usr/bin/archi-ctl --shm-name "$shm" status 2>&1) &&
  fail "a user outside archi was served"
grep -q "only members of group 'archi'" <<<"$out" || fail "refusal does not name the group: $out"
grep -qi 'not real-time' /tmp/archi-pkgtest.log && fail "the core's user did not get SCHED_FIFO"
say "ok: packages install, the core runs real-time as archi-rtcore, serves group archi only"
