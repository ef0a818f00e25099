#!/usr/bin/env bash
# mutmut's results between machines (docs/testing.md, issue 19): a full mutation pass takes hours, more than
# one working session, and a session may start on a fresh machine where mutants/ (ignored) is gone.
#
#   scripts/mutation_state.sh save      mutmut's verdicts (mutants/**/*.py.meta) and its test map
#                                       (mutants/mutmut-stats.json) into results/mutation/ (tracked: commit it)
#   scripts/mutation_state.sh restore   the saved files back into mutants/, where they are missing
#
# mutmut 3 keeps a verdict while its function's source hash is unchanged and re-runs the mutants of changed
# functions, and re-maps tests whose file changed (by content hash), so a restored pass goes on from where the
# saved one stopped, and is still correct after code or tests changed in between.
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
saved=results/mutation
case "${1:-}" in
    save)
        [ -f mutants/mutmut-stats.json ] || { echo "mutation_state: nothing to save (no mutants/mutmut-stats.json)" >&2; exit 1; }
        rm -rf "$saved" && mkdir -p "$saved"
        (cd mutants && find . -name '*.py.meta' -o -name mutmut-stats.json) | while read -r f; do
            mkdir -p "$saved/$(dirname "$f")"
            cp -p "mutants/$f" "$saved/$f"
        done
        echo "mutation_state: saved $(find "$saved" -name '*.meta' | wc -l) modules' verdicts into $saved/" ;;
    restore)
        [ -d "$saved" ] || { echo "mutation_state: no saved state in $saved/; mutmut starts a new pass"; exit 0; }
        n=0
        while read -r f; do
            if [ ! -e "mutants/$f" ]; then
                mkdir -p "mutants/$(dirname "$f")"
                cp "$saved/$f" "mutants/$f"
                n=$((n + 1))
            fi
        done < <(cd "$saved" && find . -type f)
        echo "mutation_state: restored $n files from $saved/ into mutants/" ;;
    *)
        echo "usage: scripts/mutation_state.sh save|restore" >&2; exit 2 ;;
esac
