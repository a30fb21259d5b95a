# Sourced by the benchmarks on long still recordings (noise_3h.sh, noise_10h.sh, track_10h.sh).
# still_log PLUMB WORK HOURS: the path of a simulated still log of HOURS at 200 Hz in WORK,
# simulated (seed 1) the first time and kept for the next runs.
still_log() {
  mkdir -p "$2"
  rec="$2/still_${3}h.csv"
  if [ ! -f "$rec" ]; then
    echo "simulating $rec ($3 h at 200 Hz)..." >&2
    "$1" simulate-still -q -o "$rec" --hours "$3" --rate 200 --seed 1
  fi
  echo "$rec"
}
