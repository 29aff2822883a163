# Source this file (bash or sh) to get the ridelab environment:
#   . tools/env.sh
# It activates .venv, puts the venv on AMENT_PREFIX_PATH (the ROS 2 wheels ship
# their share/ folders there) and sources the colcon workspace overlay.
_ridelab_root=$(cd "$(dirname "${BASH_SOURCE:-$0}")/.." 2>/dev/null && pwd)
[ -n "$_ridelab_root" ] && [ -d "$_ridelab_root/.venv" ] || _ridelab_root=$(pwd)
export VIRTUAL_ENV="$_ridelab_root/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
case ":${AMENT_PREFIX_PATH:-}:" in
  *":$VIRTUAL_ENV:"*) ;;
  *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
esac
# The ROS 2 wheels' libraries on LD_LIBRARY_PATH, as their ros_wheels_bootstrapper.pth
# would put them by re-executing each Python started without them (0.05 s each). Like the
# venv's PATH, this is for this venv: a shell that sourced this file runs other ROS-wheel
# venvs with these libraries.
_ridelab_ld=
_ridelab_first=
for _ridelab_d in "$VIRTUAL_ENV"/lib/python3*/site-packages/ros_*.libs; do
  [ -d "$_ridelab_d" ] || continue
  _ridelab_ld="$_ridelab_ld:$_ridelab_d"
  [ -n "$_ridelab_first" ] || _ridelab_first=$_ridelab_d
done
if [ -n "$_ridelab_ld" ]; then
  case ":${LD_LIBRARY_PATH:-}:" in
    *":$_ridelab_first:"*) ;;
    *) export LD_LIBRARY_PATH="$VIRTUAL_ENV/lib$_ridelab_ld${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" ;;
  esac
  export _ROS_WHEELS_BOOTSTRAP_COMPLETE=1
fi
unset _ridelab_ld _ridelab_d _ridelab_first
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
if [ -f "$_ridelab_root/ros2_ws/install/local_setup.sh" ]; then
  COLCON_CURRENT_PREFIX="$_ridelab_root/ros2_ws/install" . "$_ridelab_root/ros2_ws/install/local_setup.sh"
fi
case ":$PATH:" in
  *":$_ridelab_root/ros2_ws/install/suspension_sim/lib/suspension_sim:"*) ;;
  *) export PATH="$_ridelab_root/ros2_ws/install/suspension_sim/lib/suspension_sim:$PATH" ;;
esac
unset _ridelab_root
