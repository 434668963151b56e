# The extractor (guided proceduralization, Demir & Aliaga 2018): S, D and E.
add_library(sg_extractor STATIC
  params.cpp
  model.cpp
  segment.cpp
  verify.cpp
  discover.cpp
  emit.cpp
  emit_massing.cpp
  emit_facade.cpp
  emit_rules.cpp
  attach.cpp
  emit_follow.cpp
  emit_patterns.cpp
  looks.cpp
  facade.cpp
  massing.cpp
  outline.cpp
  evaluate.cpp
  guide.cpp
  city.cpp
  city_fit.cpp
  city_grammar.cpp
  extract.cpp)
# S and completion for point clouds; PCL only in cloud_segment.cpp and cloud_label.cpp.
add_library(sg_cloud STATIC
  points/cloud_segment.cpp
  points/cloud_label.cpp
  points/cloud_score.cpp
  points/complete.cpp
  points/cloud_eval.cpp)
target_include_directories(sg_cloud PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(sg_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(sg_cloud PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(sg_cloud PUBLIC sg_points sg_runtime sg_compare PRIVATE Eigen3::Eigen ${PCL_LIBRARIES})
# ThreadSanitizer cannot see the synchronisation inside Debian's libgomp, so
# under it normals are estimated on one thread (PCL's NormalEstimation).
if(SPLITGRAM_SANITIZE MATCHES "thread")
  target_compile_definitions(sg_cloud PRIVATE SG_NO_OPENMP=1)
endif()
find_package(NLopt REQUIRED CONFIG)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_include_directories(sg_extractor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sg_extractor PUBLIC sg_runtime sg_compare fmt::fmt PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen ${NLOPT_LIBRARIES})
