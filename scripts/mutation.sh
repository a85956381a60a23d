#!/usr/bin/env bash
# Mutation run of the physics: does a wrong sign, factor or operator in an equation make a fast
# physics test fail? Not part of CI (two to three hours on 2 cores; each scope can run alone).
#
#   scripts/mutation.sh [model|network|machines|all] [--out DIR] [--survivors]
#
# Tool: cosmic-ray 8.7.0 (pinned below, installed into DIR/venv). It edits one source file on
# disk per mutant and runs an ordinary test command, so the code under test is what a user
# runs. mutmut 3 was not chosen: it rewrites every function into a trampoline that dispatches
# through Python dictionaries at call time, which numba cannot compile.
#
# What is mutated (operators, below): + <-> -, * <-> /, and a unary minus removed, in every
# module of a scope, each mutant on its own:
#   model:   src/wind_emulator/wind_emulator/model/*.py (blade, turbine, drive train, aero,
#            induction generator, the device's rates), against the device physics tests;
#   network: src/grid_bus/grid_bus/network/ Y-bus, loads, power flow and network solve,
#            against the grid tests;
#   machines: src/grid_bus/grid_bus/network/sync_machine.py (rotor, exciter, governor),
#            against the grid tests.
# Each scope runs in its own copy of the work tree (DIR/<scope>/repo), never in this checkout;
# the scopes of `all` run at once. A session is kept: `cosmic-ray exec ../cosmic-ray.toml
# ../session.sqlite`, run inside DIR/<scope>/repo, goes on with the mutants not yet run. Compiled kernels are off for the run
# (NUMBA_DISABLE_JIT=1): a mutant is then plain Python and nothing is compiled or cached.
#
# --survivors: after tests were added, run again only the mutants that survived the last run of
# the scope (the copy gets the work tree's files again; refused when a mutated module changed,
# since the mutants are numbered by their place in it: run the scope afresh then).
#
# Output: DIR/<scope>/report.txt (scripts/mutation_report.py): the score per module and every
# surviving mutant with its line. docs/mutation.md gives the last run's figures and, for each
# survivor, the test that now kills it or the reason it cannot change a result.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage="usage: $0 [model|network|machines|all] [--out DIR] [--survivors]"
scope=all out="$root/build/mutation" survivors=0
while (($#)); do
    case "$1" in
        model|network|machines|all) scope=$1 ;;
        --out) out=$(realpath -m "${2:?$usage}"); shift ;;
        --survivors) survivors=1 ;;
        *) echo "$usage" >&2; exit 2 ;;
    esac
    shift
done
[[ -x "$root/.venv/bin/python" ]] || { echo "$0: run scripts/setup.sh first (no .venv)" >&2; exit 2; }

mkdir -p "$out"
if [[ ! -x "$out/venv/bin/cosmic-ray" ]]; then
    python3 -m venv "$out/venv"
    "$out/venv/bin/pip" install -q "cosmic-ray==8.7.0"
fi

model_modules=(model/aero.py model/blade.py model/drive_train.py model/induction_generator.py model/per_unit.py
               model/turbine.py model/wind_generator.py)
network_modules=(network/ybus.py network/loads.py network/power_flow.py network/solve.py)
machine_modules=(network/sync_machine.py)
model_tests=(test/test_drive_train_balance.py test/test_core_physics.py test/test_one_inertia_limit.py test/test_scenario_errors.py
             test/test_time_response_modes.py)
network_tests=(test/test_grid.py test/test_core_physics.py test/test_grid_dynamics.py)
operators='core/(ReplaceBinaryOperator_(Add_Sub|Sub_Add|Mul_Div|Div_Mul)|ReplaceUnaryOperator_Delete_USub)$'

toml_list() { local first=1; printf '['; for x in "$@"; do ((first)) || printf ', '; printf '"%s"' "$x"; first=0; done; printf ']'; }

run_scope() {                 # run_scope NAME PACKAGE_DIR MODULES... -- TESTS...
    local name=$1 pkg=$2; shift 2
    local modules=() tests=()
    while [[ $1 != -- ]]; do modules+=("$pkg/$1"); shift; done; shift
    tests=("$@")
    local dir="$out/$name"
    if ((survivors)); then
        [[ -f "$dir/session.sqlite" ]] || { echo "$name: no earlier run in $dir" >&2; return 2; }
        for m in "${modules[@]}"; do
            cmp -s "$root/$m" "$dir/repo/$m" || { echo "$name: $m changed since the last run; run the scope afresh" >&2; return 2; }
        done
    else
        rm -rf "$dir"; mkdir -p "$dir/repo"
    fi
    (cd "$root" && git ls-files -z | tar --null -T - -cf -) | tar -xf - -C "$dir/repo"   # the work tree's tracked files, edits included
    ln -sfn "$root/.venv" "$dir/repo/.venv"      # tests that start the CLI find it; PYTHONPATH points it at the copy
    cat > "$dir/cosmic-ray.toml" <<EOF
[cosmic-ray]
module-path = $(toml_list "${modules[@]}")
timeout = 180.0
excluded-modules = []
test-command = "env PYTHONPATH=$dir/repo/src/wind_emulator:$dir/repo/src/grid_bus NUMBA_DISABLE_JIT=1 OPENBLAS_NUM_THREADS=1 $root/.venv/bin/python -m pytest -x -q -p no:cacheprovider $(printf '%s ' "${tests[@]}")"

[cosmic-ray.distributor]
name = "local"
EOF
    cd "$dir/repo"
    if ((survivors)); then
        "$out/venv/bin/python" "$root/scripts/mutation_report.py" retry "$dir/session.sqlite"
    else
        "$out/venv/bin/cosmic-ray" init ../cosmic-ray.toml ../session.sqlite
        "$out/venv/bin/python" "$root/scripts/mutation_report.py" keep "$dir/session.sqlite" "$operators"
    fi
    echo "$name: $("$out/venv/bin/python" "$root/scripts/mutation_report.py" pending "$dir/session.sqlite") mutants; baseline first"
    "$out/venv/bin/cosmic-ray" baseline ../cosmic-ray.toml > ../baseline.txt 2>&1 \
        || { echo "$name: the tests fail without any mutant (see $dir/baseline.txt)" >&2; return 1; }
    "$out/venv/bin/cosmic-ray" exec ../cosmic-ray.toml ../session.sqlite
    "$out/venv/bin/python" "$root/scripts/mutation_report.py" report "$dir/session.sqlite" "$dir/repo" > "$dir/report.txt"
    echo "$name: $(head -1 "$dir/report.txt") ($dir/report.txt)"
}

case "$scope" in
    model)   run_scope model src/wind_emulator/wind_emulator "${model_modules[@]}" -- "${model_tests[@]}" ;;
    network) run_scope network src/grid_bus/grid_bus "${network_modules[@]}" -- "${network_tests[@]}" ;;
    machines) run_scope machines src/grid_bus/grid_bus "${machine_modules[@]}" -- "${network_tests[@]}" ;;
    all)
        pids=()
        run_scope model src/wind_emulator/wind_emulator "${model_modules[@]}" -- "${model_tests[@]}" & pids+=($!)
        run_scope network src/grid_bus/grid_bus "${network_modules[@]}" -- "${network_tests[@]}" & pids+=($!)
        run_scope machines src/grid_bus/grid_bus "${machine_modules[@]}" -- "${network_tests[@]}" & pids+=($!)
        for p in "${pids[@]}"; do wait "$p"; done ;;
esac
