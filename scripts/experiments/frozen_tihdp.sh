# Sourced by the experiment scripts: a copy of build/apps/tihdp and its learned backend in a
# temporary folder, so that a rebuild while an experiment runs changes nothing. Sets T (the
# program) and exports TIHDP_LEARNED_BACKEND. Run from the repository root.
BIN=$(mktemp -d)
cp build/apps/tihdp build/policy/libtihdp_learned.so "$BIN"/
export TIHDP_LEARNED_BACKEND="$BIN/libtihdp_learned.so"
T="$BIN/tihdp"
