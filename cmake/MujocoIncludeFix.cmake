# Debian's mujoco 2.2.2 config lists /usr/include/libqhull_r/, which only exists with
# libqhull-dev; CMake refuses non-existent interface include directories, so drop them.
# Included after find_package(mujoco) by kinefit's build and by its installed package config.
if(TARGET mujoco::mujoco)
  get_target_property(_kinefit_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  set(_kinefit_mj_inc_existing "")
  foreach(_dir IN LISTS _kinefit_mj_inc)
    if(EXISTS "${_dir}")
      list(APPEND _kinefit_mj_inc_existing "${_dir}")
    endif()
  endforeach()
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kinefit_mj_inc_existing}")
endif()
