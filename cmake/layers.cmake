# The layers of the C++ core: one folder of cpp/ each (DESIGN.md, "Layers of the C++ core"), and
# the layers each may include and link. This table is the only statement of the rule: CMake makes
# one static library per layer linked exactly to these, and every build checks each layer's
# includes against the transitive closure (cmake/check_layer_includes.cmake), so that a robot
# folder including sim/ — or any include against the arrows — fails the build.
#
# The robot's side (perception → prediction → decision → planning → kinematics → control, the
# robot's loop and ports in robot/, with models, common and wire) never includes sim/; only the wiring (rt, app, bindings) does.
# `ttbot_msgs` stands for the generated LCM types (#include <ttbot_msgs/...>).
set(TTBOT_LAYERS common models kinematics control perception prediction decision planning wire robot sim rt app bindings)
set(TTBOT_LAYER_DEPS_common)
set(TTBOT_LAYER_DEPS_models common)
set(TTBOT_LAYER_DEPS_kinematics models)
set(TTBOT_LAYER_DEPS_control kinematics)
set(TTBOT_LAYER_DEPS_perception models)
set(TTBOT_LAYER_DEPS_prediction models)
set(TTBOT_LAYER_DEPS_decision prediction)
set(TTBOT_LAYER_DEPS_planning decision kinematics)
set(TTBOT_LAYER_DEPS_wire common ttbot_msgs perception planning)  # marshalling of the robot's types
set(TTBOT_LAYER_DEPS_robot control perception planning wire)
set(TTBOT_LAYER_DEPS_sim perception planning)
set(TTBOT_LAYER_DEPS_rt robot sim)
set(TTBOT_LAYER_DEPS_app rt)
set(TTBOT_LAYER_DEPS_bindings rt)
# Layers that are the robot's own: they may never include sim/ (checked apart from the table, so
# that an edit of the table alone cannot let sim/ in).
set(TTBOT_ROBOT_LAYERS common models kinematics control perception prediction decision planning wire robot)

# Every layer the given one may include: itself and the transitive closure of its dependencies.
function(ttbot_layer_closure layer out)
  set(result ${layer})
  set(todo ${TTBOT_LAYER_DEPS_${layer}})
  while(todo)
    list(POP_FRONT todo next)
    if(NOT next IN_LIST result)
      list(APPEND result ${next})
      list(APPEND todo ${TTBOT_LAYER_DEPS_${next}})
    endif()
  endwhile()
  set(${out} ${result} PARENT_SCOPE)
endfunction()
