// What the writers in runtime/export share: atomic files, the triangles in
// group order and the names written for groups and materials. Only the
// files of runtime/export include it.
#pragma once

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "runtime/mesh/big_vector.h"
#include "runtime/mesh/mesh.h"

namespace sg::export_detail {

// A file written under a temporary name and renamed over the target on Commit;
// dropped without Commit, it removes the temporary file.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path) : path_(std::move(path)) {
    tmp_ = fmt::format("{}.tmp-{}", path_, ::getpid());
    file_ = std::fopen(tmp_.c_str(), "wb");
  }
  ~AtomicFile() {
    if (file_ != nullptr) {
      std::fclose(file_);
    }
    if (!committed_) {
      std::remove(tmp_.c_str());
    }
  }
  bool ok() const { return file_ != nullptr && !failed_; }
  const std::string& tmp_path() const { return tmp_; }

  void Write(const void* data, size_t n) {
    if (file_ != nullptr && n > 0 && std::fwrite(data, 1, n, file_) != n) {
      failed_ = true;
    }
  }
  void Write(const std::string& s) { Write(s.data(), s.size()); }

  bool Commit(std::string& error) {
    if (file_ == nullptr) {
      error = fmt::format("cannot create `{}`: {}", tmp_, std::strerror(errno));
      return false;
    }
    bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (failed_ || !closed) {
      error = fmt::format("cannot write `{}`: {}", path_, std::strerror(errno));
      return false;
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      error = fmt::format("cannot rename `{}` to `{}`: {}", tmp_, path_, std::strerror(errno));
      return false;
    }
    committed_ = true;
    return true;
  }

 private:
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  bool failed_ = false;
  bool committed_ = false;
};

// Buffers formatted text and hands it to an AtomicFile in large blocks.
class TextSink {
 public:
  explicit TextSink(AtomicFile& f) : f_(f) {}
  ~TextSink() { Flush(); }
  template <typename... Args>
  void Print(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(buf_), format, std::forward<Args>(args)...);
    if (buf_.size() > (1u << 20)) Flush();
  }
  void Flush() {
    f_.Write(buf_.data(), buf_.size());
    buf_.clear();
  }

 private:
  AtomicFile& f_;
  fmt::memory_buffer buf_;
};

// Triangle indices ordered by group (stable), and where each group starts.
struct GroupOrder {
  BigVector<uint32_t> order;
  std::vector<size_t> start;
};

GroupOrder SortByGroup(const Mesh& mesh);

// A node's triangles: positions [k0, k1) of GroupOrder::order, and with one
// node per instance, the instance's vertices [v0, v1) (the node gets its own
// vertex accessors over that range, so a reader does not load every vertex
// for every node).
struct NodeRun {
  size_t k0 = 0, k1 = 0;
  uint32_t v0 = 0, v1 = 0;
  bool own_vertices = false;
};

// Whether the mesh records its instances usably: starting at the first
// vertex and ascending (a mesh not made by Derive may record none, or only
// some); otherwise each group is written as one node.
bool InstancesRecorded(const Mesh& mesh);

// The runs of group gi: one per terminal instance when `split` asks for them
// (and InstancesRecorded holds), else the whole group.
std::vector<NodeRun> InstanceRuns(const Mesh& mesh, const GroupOrder& order, size_t gi, bool split);

// A name made of letters, digits, `_`, `-` and `.` only.
std::string Sanitize(const std::string& s);
std::string MaterialName(const Mesh& mesh, uint32_t i);
std::string GroupName(const Mesh& mesh, const MeshGroup& g);

// OBJ + MTL (obj_writer.cpp): text formatted in parallel blocks on `threads`
// threads (0: all cores), written in order, so the bytes do not depend on
// the number of threads.
bool WriteObj(const Mesh& mesh, const std::string& path, bool instance_nodes, int threads, std::string& error);

}  // namespace sg::export_detail
