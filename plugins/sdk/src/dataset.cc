#include "equivbench/dataset.h"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>

namespace equivbench {
namespace {

// HDF5 prints its own error stack to stderr by default; we turn failures into Status messages.
struct QuietHdf5 {
  QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const QuietHdf5 quiet_hdf5;

struct Handle {
  hid_t id = -1;
  herr_t (*closer)(hid_t) = nullptr;
  Handle() = default;
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), closer(c) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id(o.id), closer(o.closer) { o.id = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      if (id >= 0 && closer) closer(id);
      id = o.id;
      closer = o.closer;
      o.id = -1;
    }
    return *this;
  }
  ~Handle() {
    if (id >= 0 && closer) closer(id);
  }
  bool ok() const { return id >= 0; }
};

bool exists(hid_t loc, const std::string& name) { return H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0; }

Handle make_group(hid_t loc, const std::string& name) {
  if (exists(loc, name)) return {H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose};
  return {H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
}

template <typename T>
hid_t native_type();
template <>
hid_t native_type<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t native_type<uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t native_type<int32_t>() {
  return H5T_NATIVE_INT32;
}

template <typename T>
bool write_array(hid_t loc, const std::string& name, const std::vector<T>& data, std::vector<hsize_t> dims) {
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  if (total != data.size()) return false;
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  // chunked + compressed per episode; chunks never span episodes, so reads stay local
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (total > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    H5Pset_chunk(plist.id, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_deflate(plist.id, 1);
  }
  Handle set(H5Dcreate2(loc, name.c_str(), native_type<T>(), space.id, H5P_DEFAULT, plist.id, H5P_DEFAULT), H5Dclose);
  if (!set.ok()) return false;
  return total == 0 || H5Dwrite(set.id, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0;
}

template <typename T>
bool read_array(hid_t loc, const std::string& name, std::vector<T>* data, std::vector<hsize_t>* dims) {
  Handle set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.ok()) return false;
  Handle space(H5Dget_space(set.id), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(space.id);
  if (rank < 0) return false;
  dims->assign(rank, 0);
  H5Sget_simple_extent_dims(space.id, dims->data(), nullptr);
  hsize_t total = 1;
  for (auto d : *dims) total *= d;
  data->resize(total);
  return total == 0 || H5Dread(set.id, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data->data()) >= 0;
}

bool write_attrs(hid_t loc, const Attributes& attrs) {
  for (const auto& [key, value] : attrs.numbers) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    if (H5Aexists(loc, key.c_str()) > 0) H5Adelete(loc, key.c_str());
    Handle a(H5Acreate2(loc, key.c_str(), H5T_NATIVE_DOUBLE, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!a.ok() || H5Awrite(a.id, H5T_NATIVE_DOUBLE, &value) < 0) return false;
  }
  for (const auto& [key, value] : attrs.texts) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.id, std::max<size_t>(1, value.size()));
    H5Tset_cset(type.id, H5T_CSET_UTF8);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    if (H5Aexists(loc, key.c_str()) > 0) H5Adelete(loc, key.c_str());
    Handle a(H5Acreate2(loc, key.c_str(), type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    std::string padded = value.empty() ? std::string(1, '\0') : value;
    if (!a.ok() || H5Awrite(a.id, type.id, padded.data()) < 0) return false;
  }
  return true;
}

herr_t collect_attr(hid_t loc, const char* name, const H5A_info_t*, void* op) {
  auto* attrs = static_cast<Attributes*>(op);
  Handle a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(a.id), H5Tclose);
  H5T_class_t cls = H5Tget_class(type.id);
  if (cls == H5T_FLOAT || cls == H5T_INTEGER) {
    double v = 0;
    if (H5Aread(a.id, H5T_NATIVE_DOUBLE, &v) >= 0) attrs->numbers[name] = v;
  } else if (cls == H5T_STRING && !H5Tis_variable_str(type.id)) {
    std::string s(H5Tget_size(type.id), '\0');
    if (H5Aread(a.id, type.id, s.data()) >= 0) {
      s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
      attrs->texts[name] = s;
    }
  }
  return 0;
}

Attributes read_attrs(hid_t loc) {
  Attributes attrs;
  hsize_t idx = 0;
  H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &attrs);
  return attrs;
}

}  // namespace

// ------------------------------------------------------------------------------------------------

struct DatasetWriter::Impl {
  Handle file;
  std::string path;
  int demos = 0;
  long long samples = 0;
};

DatasetWriter::DatasetWriter() : impl_(std::make_unique<Impl>()) {}
DatasetWriter::~DatasetWriter() {
  if (impl_->file.ok()) close();
}

Status DatasetWriter::open(const std::string& path, const Attributes& file_attrs) {
  impl_->path = path;
  impl_->file = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!impl_->file.ok()) return Status::error(path + ": cannot create HDF5 file");
  Attributes attrs = file_attrs;
  attrs.numbers["schema_version"] = kDatasetSchemaVersion;
  if (!write_attrs(impl_->file.id, attrs)) return Status::error(path + ": cannot write file attributes");
  return Status::success();
}

Status DatasetWriter::write_demo(const DemoRecord& d) {
  Handle data = make_group(impl_->file.id, "data");
  std::string name = "demo_" + std::to_string(impl_->demos);
  Handle g = make_group(data.id, name);
  Handle obs = make_group(g.id, "obs");
  const hsize_t T = d.steps, N = d.points, E = d.effectors;
  std::vector<uint8_t> dones(T, 0);
  if (T > 0) dones.back() = 1;
  bool ok =
      g.ok() && obs.ok() && write_array(obs.id, "points", d.obs_points, {T, N, 3}) &&
      write_array(obs.id, "ee_pos", d.obs_ee_pos, {T, E, 3}) && write_array(obs.id, "gripper", d.obs_gripper, {T, E}) &&
      write_array(obs.id, "attached", d.obs_attached, {T, E}) && write_array(g.id, "actions", d.actions, {T, 4 * E}) &&
      write_array(g.id, "rewards", d.rewards, {T}) && write_array(g.id, "dones", dones, {T});
  Attributes attrs = d.attrs;
  attrs.numbers["num_samples"] = static_cast<double>(T);
  ok = ok && write_attrs(g.id, attrs);
  if (!ok) return Status::error(impl_->path + ": cannot write " + name + " (array sizes do not match its shape?)");
  ++impl_->demos;
  impl_->samples += static_cast<long long>(T);
  return Status::success();
}

Status DatasetWriter::write_member(int group, int member, const PretrainMember& s) {
  Handle root = make_group(impl_->file.id, "pretrain");
  Handle g = make_group(root.id, "group_" + std::to_string(group));
  Handle m = make_group(g.id, "member_" + std::to_string(member));
  const hsize_t F = s.frames, N = s.points, V = s.vertices;
  bool ok = m.ok() && write_array(m.id, "points", s.points_xyz, {F, N, 3}) &&
            write_array(m.id, "mesh", s.mesh_xyz, {F, V, 3}) && write_attrs(m.id, s.attrs);
  if (!ok) return Status::error(impl_->path + ": cannot write pretrain group " + std::to_string(group));
  impl_->samples += static_cast<long long>(F);
  Attributes count;
  count.numbers["vertices"] = static_cast<double>(V);
  write_attrs(impl_->file.id, count);
  return Status::success();
}

Status DatasetWriter::write_mesh_triangles(const std::vector<int32_t>& triangles) {
  if (!write_array(impl_->file.id, "mesh_triangles", triangles, {triangles.size() / 3, 3}))
    return Status::error(impl_->path + ": cannot write mesh_triangles");
  return Status::success();
}

Status DatasetWriter::close() {
  if (!impl_->file.ok()) return Status::success();
  Attributes totals;
  totals.numbers["total"] = static_cast<double>(impl_->samples);
  totals.numbers["demos"] = static_cast<double>(impl_->demos);
  Handle data = make_group(impl_->file.id, "data");
  bool ok = write_attrs(data.id, totals);
  ok = H5Fflush(impl_->file.id, H5F_SCOPE_GLOBAL) >= 0 && ok;
  impl_->file = Handle();
  if (!ok) return Status::error(impl_->path + ": cannot finish the file");
  return Status::success();
}

// ------------------------------------------------------------------------------------------------

struct DatasetReader::Impl {
  Handle file;
  std::string path;
  Attributes attrs;
  int demos = 0;
  std::vector<int> group_sizes;
};

DatasetReader::DatasetReader() : impl_(std::make_unique<Impl>()) {}
DatasetReader::~DatasetReader() = default;

Status DatasetReader::open(const std::string& path) {
  impl_->path = path;
  if (FILE* f = std::fopen(path.c_str(), "rb"))
    std::fclose(f);
  else
    return Status::error(path + ": dataset not found");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    return Status::error(path + ": not a readable HDF5 file (truncated or another format)");
  impl_->file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!impl_->file.ok()) return Status::error(path + ": cannot open HDF5 file (truncated?)");
  impl_->attrs = read_attrs(impl_->file.id);
  auto v = impl_->attrs.numbers.find("schema_version");
  if (v == impl_->attrs.numbers.end())
    return Status::error(path + ": not an EquivBench dataset (no schema_version attribute)");
  if (v->second != static_cast<double>(kDatasetSchemaVersion))  // compared as read: a damaged value may be any double
    return Status::error(path + ": dataset schema version " + std::to_string(v->second) +
                         ", this build reads version " + std::to_string(kDatasetSchemaVersion));
  while (exists(impl_->file.id, "data") &&
         H5Lexists(impl_->file.id, ("data/demo_" + std::to_string(impl_->demos)).c_str(), H5P_DEFAULT) > 0)
    ++impl_->demos;
  for (int g = 0;; ++g) {
    std::string gname = "pretrain/group_" + std::to_string(g);
    if (!exists(impl_->file.id, "pretrain") || H5Lexists(impl_->file.id, gname.c_str(), H5P_DEFAULT) <= 0) break;
    int m = 0;
    while (H5Lexists(impl_->file.id, (gname + "/member_" + std::to_string(m)).c_str(), H5P_DEFAULT) > 0) ++m;
    impl_->group_sizes.push_back(m);
  }
  return Status::success();
}

const Attributes& DatasetReader::file_attributes() const { return impl_->attrs; }
int DatasetReader::num_demos() const { return impl_->demos; }
int DatasetReader::num_groups() const { return static_cast<int>(impl_->group_sizes.size()); }
int DatasetReader::group_size(int group) const { return impl_->group_sizes.at(group); }

Status DatasetReader::read_demo(int index, DemoRecord* d) const {
  std::string name = "data/demo_" + std::to_string(index);
  Handle g(H5Gopen2(impl_->file.id, name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) return Status::error(impl_->path + ": no group " + name);
  std::vector<hsize_t> dims;
  std::vector<uint8_t> dones;
  bool ok = read_array(g.id, "obs/points", &d->obs_points, &dims) && dims.size() == 3;
  if (ok) {
    d->steps = static_cast<int>(dims[0]);
    d->points = static_cast<int>(dims[1]);
  }
  ok = ok && read_array(g.id, "obs/ee_pos", &d->obs_ee_pos, &dims) && dims.size() == 3;
  if (ok) d->effectors = static_cast<int>(dims[1]);
  ok = ok && read_array(g.id, "obs/gripper", &d->obs_gripper, &dims) &&
       read_array(g.id, "obs/attached", &d->obs_attached, &dims) && read_array(g.id, "actions", &d->actions, &dims) &&
       dims.size() == 2 && static_cast<int>(dims[1]) == 4 * d->effectors &&
       read_array(g.id, "rewards", &d->rewards, &dims);
  if (!ok) return Status::error(impl_->path + ": " + name + " is incomplete or has the wrong shapes (truncated?)");
  d->attrs = read_attrs(g.id);
  return Status::success();
}

Status DatasetReader::read_member(int group, int member, PretrainMember* s) const {
  std::string name = "pretrain/group_" + std::to_string(group) + "/member_" + std::to_string(member);
  Handle m(H5Gopen2(impl_->file.id, name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!m.ok()) return Status::error(impl_->path + ": no group " + name);
  std::vector<hsize_t> dims;
  bool ok = read_array(m.id, "points", &s->points_xyz, &dims) && dims.size() == 3;
  if (ok) {
    s->frames = static_cast<int>(dims[0]);
    s->points = static_cast<int>(dims[1]);
  }
  ok = ok && read_array(m.id, "mesh", &s->mesh_xyz, &dims) && dims.size() == 3;
  if (ok) s->vertices = static_cast<int>(dims[1]);
  if (!ok) return Status::error(impl_->path + ": " + name + " is incomplete or has the wrong shapes (truncated?)");
  s->attrs = read_attrs(m.id);
  return Status::success();
}

Status DatasetReader::read_mesh_triangles(std::vector<int32_t>* triangles) const {
  triangles->clear();
  if (!exists(impl_->file.id, "mesh_triangles")) return Status::success();
  std::vector<hsize_t> dims;
  if (!read_array(impl_->file.id, "mesh_triangles", triangles, &dims) || dims.size() != 2 || dims[1] != 3)
    return Status::error(impl_->path + ": mesh_triangles is incomplete or not [M, 3] (truncated?)");
  return Status::success();
}

}  // namespace equivbench
