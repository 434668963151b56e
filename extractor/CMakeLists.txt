# The extractor (guided proceduralization, Demir & Aliaga 2018): S, D and E.
add_library(sg_extractor STATIC
  params.cpp
  model.cpp
  segment.cpp
  verify.cpp
  discover.cpp
  emit.cpp
  emit_massing.cpp
  looks.cpp
  facade.cpp
  massing.cpp
  evaluate.cpp
  guide.cpp
  city.cpp
  city_fit.cpp
  city_grammar.cpp
  extract.cpp)
find_package(NLopt REQUIRED CONFIG)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_include_directories(sg_extractor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sg_extractor PUBLIC sg_runtime sg_compare fmt::fmt PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen ${NLOPT_LIBRARIES})
