pidloc_add_component(geometry
  SOURCES pose.cpp lie.cpp
  PUBLIC_DEPS Eigen3::Eigen)
