# Sourced by the side-by-side benchmarks: one line naming where a figure was measured.
# machine_line BINARY: CPU model and cores, the compiler that built plumb, and today's date.
machine_line() {
  cpu=$(awk -F': ' '/^model name/ { print $2; exit }' /proc/cpuinfo 2>/dev/null)
  cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$(dirname "$1")/CMakeCache.txt" 2>/dev/null)
  ver=$(${cxx:-c++} --version 2>/dev/null | head -n 1)
  echo "machine: ${cpu:-unknown CPU}, $(nproc) cores; compiler: ${ver:-unknown}; date: $(date -u +%Y-%m-%d)"
}
