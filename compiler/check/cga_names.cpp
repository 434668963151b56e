#include "compiler/check/cga_names.h"

namespace sg {

const std::set<std::string>& IgnoredCgaOperations() {
  static const std::set<std::string> names = {
      "copyUV", "cleanupGeometry", "reduceGeometry", "envelope", "trim", "rectify", "modify", "roofRidge", "union",
      "subtract", "intersect", "alignScopeToGeometryBBox", "footprint", "insertAlongUV", "resetGeometry", "setMaterial",
      // Older CityEngine names, no longer in the reference.
      "offsetUV"};
  return names;
}

const std::set<std::string>& ApproximatedCgaOperations() {
  static const std::set<std::string> names = {"splitArea",      "innerRectangle", "shapeL",
                                              "shapeU",         "shapeO",         "setbackPerEdge",
                                              "setbackToArea",  "splitAndSetbackPerimeter", "inline"};
  return names;
}

const std::set<std::string>& NonGeometricCgaOperations() {
  static const std::set<std::string> names = {"report", "label",    "tag",        "deleteTags",
                                              "setTagsFromEdgeAttrs", "setPivot", "setNormals", "softenNormals"};
  return names;
}

const std::set<std::string>& QuietAnnotations() {
  static const std::set<std::string> names = {
      "Hidden", "Group", "Order", "Handle", "Color", "File", "Directory", "Angle", "Percent", "Distance",
      "Location", "Macro", "InPorts", "OutPorts", "Static", "Dynamic", "Description", "Enum", "Range",
      "StartRule", "Grammar", "Rename", "Tooltip", "CompressedName", "Internal", "StartScope", "StartLot",
      "Extracted"};
  return names;
}

}  // namespace sg
