#!/bin/sh
# Usage: interrupt_when_looping.sh OUTPUT_LOG demlab run PROTOCOL ...
# Runs the command, waits until the protocol says it is looping (so that a
# slow start on a loaded machine cannot be mistaken for the interrupt
# failing), then sends SIGINT twice, 1 ms apart, as `timeout` and batch
# schedulers do (to the process and to its group). Prints the command's
# output and exits with its status.
log=$1
shift
"$@" >"$log" 2>&1 &
pid=$!
tries=0
until grep -q "looping" "$log" 2>/dev/null; do
  tries=$((tries + 1))
  if [ "$tries" -gt 1200 ] || ! kill -0 "$pid" 2>/dev/null; then
    echo "interrupt_when_looping: the protocol never reported looping"
    cat "$log"
    kill -KILL "$pid" 2>/dev/null
    exit 3
  fi
  sleep 0.05
done
kill -INT "$pid"
sleep 0.001
kill -INT "$pid" 2>/dev/null
wait "$pid"
code=$?
cat "$log"
exit "$code"
