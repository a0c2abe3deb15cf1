# pidloc::backend: the sliding-window smoother and the batch pose-graph optimizer.
pidloc_add_component(backend
  SOURCES
    pose_propagation.cpp
    pose_graph.cpp
    batch_optimizer.cpp
    g2o_reader.cpp
    g2o_writer.cpp
    smoother_factors.cpp
    sliding_window_smoother.cpp
    keyframe_selector.cpp
    keyframe_smoother.cpp
  PUBLIC_DEPS pidloc::factors)
