#include "compiler/check/cga_names.h"

namespace sg {

const std::set<std::string>& IgnoredCgaOperations() {
  static const std::set<std::string> names = {
      "setupProjection", "projectUV",     "texture",       "tileUV",          "scaleUV",
      "translateUV",     "rotateUV",      "normalizeUV",   "deleteUV",        "copyUV",
      "report",          "label",         "setPivot",      "softenNormals",   "setNormals",
      "cleanupGeometry", "reduceGeometry", "convexify",    "envelope",        "tag",
      "deleteTags",      "setTagsFromEdgeAttrs", "trim",   "mirrorScope",     "rectify",
      "modify",          "resetMaterial", "taper",         "roofRidge",       "union",
      "subtract",        "intersect",     "deleteHoles",   "reverseNormals",  "alignScopeToGeometry",
      "alignScopeToGeometryBBox", "footprint", "insertAlongUV", "resetGeometry", "rotate",
      "translate",       "primitiveCylinder", "primitiveSphere", "primitiveCone", "primitiveDisk",
      "setMaterial"};
  return names;
}

const std::set<std::string>& ApproximatedCgaOperations() {
  static const std::set<std::string> names = {"splitArea",      "innerRectangle", "shapeL",
                                              "shapeU",         "shapeO",         "setbackPerEdge",
                                              "setbackToArea",  "splitAndSetbackPerimeter", "inline"};
  return names;
}

const std::set<std::string>& QuietAnnotations() {
  static const std::set<std::string> names = {
      "Hidden", "Group", "Order", "Handle", "Color", "File", "Directory", "Angle", "Percent", "Distance",
      "Location", "Macro", "InPorts", "OutPorts", "Static", "Dynamic", "Description", "Enum", "Range",
      "StartRule", "Grammar", "Rename", "Tooltip", "CompressedName", "Internal", "StartScope", "StartLot",
      "Extracted", "Label", "Info", "Placeholder"};
  return names;
}

}  // namespace sg
