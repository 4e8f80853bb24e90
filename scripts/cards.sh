#!/usr/bin/env bash
# The result cards of every shipped method under the protocol (python -m uavnav_mj.eval --protocol),
# written into docs/results/cards/, then the leaderboard page built from them into docs/board/ (the site's Leaderboard page embeds it).
# Run it from a clean checkout (a card from a dirty tree is refused):
#   bash scripts/cards.sh                 # the quick run (100 seeds a world and condition)
#   FULL=1 WORKERS=2 bash scripts/cards.sh  # the full run (1,000)
# The 1 Hz methods (rl-1hz, ensemble-rl-1hz) are the policies alone as trained (v1 queries a policy at 1 or 10 Hz).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
PROTOCOL=${PROTOCOL:-v1}
WORKERS=${WORKERS:-1}
OUT=${OUT:-docs/results/cards}
METHODS=${METHODS:-"rl-1hz rl-10hz clf-qp clf-cbf-qp clf-cbf-qp-novmax lidar-cbf goal-cbf oracle-cbf ensemble-rl-1hz ensemble-rl-10hz ensemble-lidar-cbf goal-cbf-tracked ensemble-lidar-cbf-tracked"}
run=quick
extra=()
if [ -n "${FULL:-}" ]; then run=full; extra=(--full); fi
mkdir -p "$OUT"
# the cards are written to a staging folder and copied into OUT at the end: overwriting a committed
# card in place would dirty the checkout, and the next card would then be refused
STAGE=${STAGE:-$(mktemp -d)}
for m in $METHODS; do
  card="$OUT/$PROTOCOL-$run-$m.json"
  if [ -f "$card" ] && [ -z "${AGAIN:-}" ]; then echo "kept $card"; continue; fi
  "$PY" -m uavnav_mj.eval --protocol "$PROTOCOL" "${extra[@]}" --method "$m" --card "$STAGE/$(basename "$card")" \
    --workers "$WORKERS" --no-progress | tail -n 1
done
cp "$STAGE"/*.json "$OUT"/ 2>/dev/null || true
"$PY" -m uavnav_mj.eval.leaderboard "$OUT"/"$PROTOCOL-$run"-*.json --out docs/board
