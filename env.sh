# Source me (". ./env.sh") for a shell with ROS, the venv and fsa_evolve on the paths:
# then `fsa-evolve ...`, `rosrun fsa_evolve evolve.py ...` and `roslaunch fsa_evolve ...` work.
_fsa_evolve_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)"
if [ ! -f "$_fsa_evolve_root/build/devel/setup.bash" ]; then
  echo "env.sh: no build yet; run 'make deps' in $_fsa_evolve_root first" >&2
  return 1 2>/dev/null || exit 1
fi
# catkin's setup.bash reads unset variables: it fails under 'set -u', so lift it meanwhile.
case $- in *u*) _fsa_evolve_u=1; set +u ;; *) _fsa_evolve_u= ;; esac
. "$_fsa_evolve_root/build/devel/setup.bash"
export VIRTUAL_ENV="$_fsa_evolve_root/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
export DRAKE_ALLOW_NETWORK=none
export MPLBACKEND=Agg
[ -n "$_fsa_evolve_u" ] && set -u
unset _fsa_evolve_u _fsa_evolve_root
