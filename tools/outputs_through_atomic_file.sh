#!/usr/bin/env bash
# Every file plumb writes goes through io::AtomicFile (a unique temporary name beside the
# target, renamed into place whole): no other place in src/, apps/ or python/src opens a file
# for writing. The exceptions are listed here with their reason.
#   outputs_through_atomic_file.sh SOURCE_DIR   (CTest: lint.OutputsThroughAtomicFile)
set -euo pipefail
cd "$1"
# Writing primitives: streams, stdio opened for writing or appending, POSIX open with O_WRONLY
# or O_RDWR, and copies or renames onto a path.
pattern='std::ofstream|std::fstream|fopen\([^)]*"[wa]|::open\([^)]*O_(WRONLY|RDWR)|std::filesystem::(copy|rename)|[^_]rename\(|mkstemp\('
# The live recording is written as it arrives so that an interrupted or crashed session keeps
# every line received (capture/recorder.cpp); the atomic file itself (io/atomic_file.cpp).
allowed='^src/io/atomic_file\.cpp:|^src/capture/recorder\.cpp:'
hits=$(grep -rnE "$pattern" src apps python/src 2>/dev/null | grep -vE "$allowed" || true)
if [[ -n "$hits" ]]; then
  echo "a file opened for writing outside io::AtomicFile (write through AtomicFile or write_file_atomic):"
  echo "$hits"
  exit 1
fi
echo "src/, apps/, python/src: every output through io::AtomicFile (and the live recording)"
