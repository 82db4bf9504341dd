#!/bin/bash
# bench/all.sh: every benchmark row of the table in docs/performance.md, in one run, one after the
# other (run it on an otherwise idle machine). Criterion medians go to target/criterion; this
# prints each benchmark's summary line. Takes about 18 minutes on the 2-core machine. The model
# update, the controller step and the plant steps run for each shipped robot (HOAP-2, G1, Talos),
# Pinocchio's model update on the same three URDFs (when bench/pinocchio/run.sh has built it);
# bench/pinocchio/side_by_side.sh interleaves the model updates with Pinocchio's, robot by robot.
#   bench/all.sh [--quick]   (--quick: 1 s warm-up, 5 s measurement per benchmark)
set -euo pipefail
cd "$(dirname "$0")/.."
args=()
[ "${1:-}" = "--quick" ] && args=(-- --warm-up-time 1 --measurement-time 5)
date -u +"%F %T UTC"; uptime
# Criterion prints a long benchmark name on its own line before "time:"; keep the two together.
run() {
  echo "== cargo bench $*"
  cargo bench -q "$@" 2>&1 | awk '/^Benchmarking|^Found|^  [0-9]+ \(|^$|change:|Performance has|No change|Change within|thrpt:/ {next} /time:/ {sub(/^ +/, ""); print (name != "" ? name " " : "") $0; name=""; next} /instructions|steps|adapter|^\|/ {print; next} {name=$0}'
}
run -p rns-control --bench model_update "${args[@]}"   # HOAP-2, G1, Talos
if [ -x target/pinocchio/model_update ]; then
  echo "== Pinocchio C++ (bench/pinocchio/run.sh built it), HOAP-2, G1, Talos"; bench/pinocchio/run.sh --run-only
else
  echo "== Pinocchio C++: not built (run bench/pinocchio/run.sh once; it needs PyPI)"
fi
run -p rns-control --bench controller_step "${args[@]}"
run -p sandbox --bench plant_step "${args[@]}"
run -p sandbox --bench exact_step "${args[@]}"
run -p sandbox --bench feet "${args[@]}"
run -p sandbox --bench render "${args[@]}"
echo "== cargo bench -p sandbox --bench render_costs"; cargo bench -q -p sandbox --bench render_costs 2>&1 | grep -v XDG_RUNTIME_DIR
echo "== cargo bench -p sandbox --bench default_run"; cargo bench -q -p sandbox --bench default_run 2>&1 | tail -15
uptime
