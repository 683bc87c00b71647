#include "train.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "equivbench/dataset.h"

namespace fs = std::filesystem;

namespace equivbench::nn {

void set_threads(int threads) {
  torch::set_num_threads(std::max(1, threads));
  static bool interop_set = false;  // may be set once per process, before any parallel work
  if (!interop_set) {
    try {
      torch::set_num_interop_threads(1);
    } catch (const c10::Error&) {
    }
    interop_set = true;
  }
}

Status load_demo_frames(const std::vector<std::string>& paths, DemoFrames* out) {
  std::vector<torch::Tensor> pts, ee, act, grip;
  out->demo.clear();
  int demo_index = 0;
  for (const auto& path : paths) {
    DatasetReader reader;
    if (Status s = reader.open(path); !s) return s;
    for (int d = 0; d < reader.num_demos(); ++d, ++demo_index) {
      DemoRecord rec;
      if (Status s = reader.read_demo(d, &rec); !s) return s;
      const int64_t T = rec.steps, N = rec.points, E = rec.effectors;
      if (T == 0) continue;
      pts.push_back(torch::from_blob(rec.obs_points.data(), {T, N, 3}, torch::kFloat).clone());
      ee.push_back(torch::from_blob(rec.obs_ee_pos.data(), {T, E, 3}, torch::kFloat).clone());
      act.push_back(torch::from_blob(rec.actions.data(), {T, E, 4}, torch::kFloat).clone());
      grip.push_back(torch::from_blob(rec.obs_gripper.data(), {T, E}, torch::kFloat).clone());
      out->demo.insert(out->demo.end(), T, demo_index);
    }
  }
  if (pts.empty()) return Status::error("the demonstration datasets hold no frames");
  out->points = torch::cat(pts);
  out->ee = torch::cat(ee);
  out->actions = torch::cat(act);
  out->gripper = torch::cat(grip);
  return Status::success();
}

Status load_pretrain(const std::vector<std::string>& paths, PretrainData* out) {
  *out = PretrainData();
  for (const auto& path : paths) {
    DatasetReader reader;
    if (Status s = reader.open(path); !s) return s;
    for (int g = 0; g < reader.num_groups(); ++g) {
      std::vector<torch::Tensor> pts, mesh;
      int64_t frames = -1;
      for (int m = 0; m < reader.group_size(g); ++m) {
        PretrainMember rec;
        if (Status s = reader.read_member(g, m, &rec); !s) return s;
        pts.push_back(torch::from_blob(rec.points_xyz.data(), {rec.frames, rec.points, 3}, torch::kFloat).clone());
        mesh.push_back(torch::from_blob(rec.mesh_xyz.data(), {rec.frames, rec.vertices, 3}, torch::kFloat).clone());
        frames = frames < 0 ? rec.frames : std::min<int64_t>(frames, rec.frames);
      }
      if (pts.size() < 2) continue;  // a pair needs two members
      const int group = static_cast<int>(out->points.size());
      out->points.push_back(pts);
      out->mesh.push_back(mesh);
      for (int64_t f = 0; f < frames; ++f) out->pairs.push_back({group, static_cast<int>(f)});
    }
  }
  if (out->pairs.empty()) return Status::error("the pre-training datasets hold no pairs");
  return Status::success();
}

torch::Tensor SimTransform::points(const torch::Tensor& x) const {
  const auto p = pivot.to(x.dtype());
  return torch::matmul(x - p, linear.to(x.dtype()).t()) + p + shift.to(x.dtype());
}

torch::Tensor SimTransform::vectors(const torch::Tensor& v) const { return torch::matmul(v, linear.to(v.dtype()).t()); }

SimTransform random_transform(Rng& rng, bool yaw, bool scale, bool translate, const std::array<double, 3>& pivot) {
  double theta = yaw ? rng.uniform(0.0, 2 * M_PI) : 0.0;
  double s[3] = {1, 1, 1};
  if (scale)
    while (true) {
      for (double& x : s) x = rng.uniform(1.0, 2.0);
      if (std::max({s[0], s[1], s[2]}) / std::min({s[0], s[1], s[2]}) <= 1.33) break;
    }
  const double c = std::cos(theta), sn = std::sin(theta);
  const double m[9] = {c * s[0], -sn * s[1], 0, sn * s[0], c * s[1], 0, 0, 0, s[2]};
  SimTransform t;
  t.linear = torch::tensor(std::vector<double>(m, m + 9), torch::kDouble).view({3, 3});
  t.pivot = torch::tensor(std::vector<double>(pivot.begin(), pivot.end()), torch::kDouble);
  std::vector<double> shift = {0, 0, 0};
  if (translate) {
    shift[0] = rng.uniform(-0.2, 0.2);
    shift[1] = rng.uniform(-0.2, 0.2);
  }
  t.shift = torch::tensor(shift, torch::kDouble);
  return t;
}

torch::Tensor sample_indices(int64_t total, int64_t n, Rng& rng) {
  std::vector<int64_t> idx(total);
  for (int64_t i = 0; i < total; ++i) idx[i] = i;
  const int64_t take = std::min(n, total);
  for (int64_t i = 0; i < take; ++i) std::swap(idx[i], idx[i + static_cast<int64_t>(rng.below(total - i))]);
  idx.resize(take);
  return torch::tensor(idx, torch::kLong);
}

torch::Tensor sample_rows(const torch::Tensor& x, int64_t n, Rng& rng) {
  if (n >= x.size(0)) return x;
  return x.index_select(0, sample_indices(x.size(0), n, rng));
}

Trainer::Trainer(std::vector<torch::Tensor> params, double lr, int64_t steps, double clip)
    : Trainer(std::vector<ParamGroup>{{std::move(params), 1.0}}, lr, steps, clip) {}

namespace {
std::vector<torch::optim::OptimizerParamGroup> adam_groups(const std::vector<ParamGroup>& groups) {
  std::vector<torch::optim::OptimizerParamGroup> out;
  for (const auto& g : groups) out.emplace_back(g.params);
  return out;
}
}  // namespace

Trainer::Trainer(std::vector<ParamGroup> groups, double lr, int64_t steps, double clip)
    : adam_(adam_groups(groups), torch::optim::AdamOptions(lr).betas({0.9, 0.999})),
      lr_(lr),
      steps_(std::max<int64_t>(1, steps)),
      clip_(clip) {
  for (const auto& g : groups) {
    params_.insert(params_.end(), g.params.begin(), g.params.end());
    lr_scales_.push_back(g.lr_scale);
  }
}

double Trainer::lr_at(int64_t step) const {
  const double warm = std::max(1.0, 0.02 * steps_);
  if (step < warm) return lr_ * (step + 1) / warm;
  const double progress = std::min(1.0, (step - warm) / std::max(1.0, steps_ - warm));
  return lr_ * (0.01 + 0.99 * 0.5 * (1 + std::cos(M_PI * progress)));
}

bool Trainer::step(const torch::Tensor& loss) {
  const double value = loss.item<double>();
  if (!std::isfinite(value)) {
    ++skipped_;
    ++skipped_in_row_;
    adam_.zero_grad();
    return false;
  }
  skipped_in_row_ = 0;
  adam_.zero_grad();
  loss.backward();
  torch::nn::utils::clip_grad_norm_(params_, clip_);
  auto& groups = adam_.param_groups();
  for (size_t g = 0; g < groups.size(); ++g)
    static_cast<torch::optim::AdamOptions&>(groups[g].options()).lr(lr_at(step_) * lr_scales_[g]);
  adam_.step();
  ++step_;
  return true;
}

Status Trainer::status() const {
  if (skipped_in_row_ >= 10)
    return Status::error("training aborted: " + std::to_string(skipped_in_row_) + " non-finite losses in a row (" +
                         std::to_string(skipped_) + " skipped in all)");
  return Status::success();
}

Status save_checkpoint(const std::string& path, torch::nn::Module& module, const nlohmann::json& config) {
  const std::string tmp = path + ".tmp";
  try {
    torch::serialize::OutputArchive archive;
    module.save(archive);
    archive.write("equivbench_config", c10::IValue(config.dump()));
    archive.save_to(tmp);
  } catch (const std::exception& e) {
    return Status::error(path + ": cannot write checkpoint: " + e.what());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return Status::error(path + ": cannot rename checkpoint into place: " + ec.message());
  return Status::success();
}

Status read_checkpoint_config(const std::string& path, nlohmann::json* config) {
  if (!fs::exists(path)) return Status::error(path + ": checkpoint not found");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    c10::IValue value;
    if (!archive.try_read("equivbench_config", value) || !value.isString())
      return Status::error(path + ": not an EquivBench checkpoint (no configuration inside)");
    *config = nlohmann::json::parse(value.toStringRef(), nullptr, false);
    if (config->is_discarded()) return Status::error(path + ": the checkpoint's configuration is not valid JSON");
  } catch (const std::exception& e) {
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    return Status::error(path + ": cannot read checkpoint (truncated or corrupted?): " + what);
  }
  return Status::success();
}

Status read_checkpoint_of_kind(const std::string& path, const std::string& kind, nlohmann::json* config) {
  if (Status s = read_checkpoint_config(path, config); !s) return s;
  if (config->value("kind", "") != kind)
    return Status::error(path + ": a checkpoint of kind '" + config->value("kind", "?") + "', expected '" + kind + "'");
  return Status::success();
}

Status load_checkpoint(const std::string& path, torch::nn::Module& module) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    module.load(archive);
  } catch (const std::exception& e) {
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    return Status::error(path + ": cannot load the network from the checkpoint: " + what);
  }
  return Status::success();
}

ConfigBlock ConfigBlock::block(const std::string& key) const {
  const nlohmann::json& j = at(key);
  if (!j.is_object()) throw std::invalid_argument(name(key) + " is " + j.dump() + ", not a block of keys");
  return ConfigBlock(j, name(key) + ".");
}

const nlohmann::json& ConfigBlock::at(const std::string& key) const {
  if (!contains(key)) throw std::invalid_argument(name(key) + " is missing");
  return json_->at(key);
}

int64_t config_size(const ConfigBlock& cfg, const std::string& key, int64_t lo, int64_t hi) {
  const nlohmann::json& v = cfg.at(key);
  if (!v.is_number_integer()) throw std::invalid_argument(cfg.name(key) + " is " + v.dump() + ", not an integer");
  const int64_t n = v.get<int64_t>();
  if (n < lo || n > hi)
    throw std::invalid_argument(cfg.name(key) + " = " + std::to_string(n) + " is outside [" + std::to_string(lo) +
                                ", " + std::to_string(hi) + "]");
  return n;
}

double config_scale(const ConfigBlock& cfg, const std::string& key) {
  const nlohmann::json& v = cfg.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() <= 0)
    throw std::invalid_argument(cfg.name(key) + " is " + v.dump() + ", not a positive number");
  return v.get<double>();
}

TensorShapes tensor_shapes(torch::nn::Module& module) {
  TensorShapes shapes;
  for (const auto& named : {module.named_parameters(), module.named_buffers()})
    for (const auto& kv : named) shapes.emplace_back(kv.key(), kv.value().sizes().vec());
  return shapes;
}

Status check_loaded_weights(const std::string& path, const TensorShapes& built, torch::nn::Module& loaded) {
  const TensorShapes now = tensor_shapes(loaded);
  for (size_t i = 0; i < built.size() && i < now.size(); ++i)
    if (now[i].second != built[i].second)
      return Status::error(path + ": the stored weights do not match the configuration: " + built[i].first + " is " +
                           c10::str(c10::IntArrayRef(now[i].second)) + ", the configuration builds " +
                           c10::str(c10::IntArrayRef(built[i].second)));
  torch::NoGradGuard no_grad;
  for (const auto& named : {loaded.named_parameters(), loaded.named_buffers()})
    for (const auto& kv : named)
      if (kv.value().is_floating_point() && !torch::isfinite(kv.value()).all().item<bool>())
        return Status::error(path + ": non-finite values in the stored weights (" + kv.key() + ")");
  return Status::success();
}

void report_progress(const TrainContext& ctx, int64_t step, int64_t steps, double loss, const std::string& what,
                     double base, double span) {
  if (!ctx.progress) return;
  const int64_t every = std::max<int64_t>(1, steps / 50);
  if (step % every != 0 && step != steps - 1) return;
  ctx.progress({base + span * static_cast<double>(step + 1) / steps, loss, what});
}

}  // namespace equivbench::nn

#include "bc_common.h"

namespace equivbench::nn {

Status count_pretrain_clouds(const std::vector<std::string>& paths, int64_t* count) {
  *count = 0;
  for (const auto& path : paths) {
    DatasetReader reader;
    if (Status s = reader.open(path); !s) return s;
    for (int g = 0; g < reader.num_groups(); ++g)
      for (int m = 0; m < reader.group_size(g); ++m) {
        PretrainMember rec;
        if (Status s = reader.read_member(g, m, &rec); !s) return s;
        *count += rec.frames;
      }
  }
  return Status::success();
}

void write_bc_action(const torch::Tensor& prediction, double v_ref, Action* action) {
  const int64_t E = prediction.size(1);
  const auto p = prediction[0].to(torch::kDouble).contiguous();
  action->values.assign(4 * E, 0.f);
  for (int64_t e = 0; e < E; ++e) {
    for (int d = 0; d < 3; ++d) action->values[4 * e + d] = static_cast<float>(p[e][d].item<double>() * v_ref);
    action->values[4 * e + 3] = static_cast<float>(p[e][3].item<double>());
  }
}

void copy_module_state(torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  auto src = from.named_parameters(), dst = to.named_parameters();
  for (auto& kv : dst) kv.value().copy_(src[kv.key()]);
  auto sb = from.named_buffers(), db = to.named_buffers();
  for (auto& kv : db) kv.value().copy_(sb[kv.key()]);
}

void observation_tensors(const Observation& obs, int64_t n, Rng& rng, torch::Tensor* cloud, torch::Tensor* ee) {
  const int64_t N = obs.num_points(), E = obs.num_effectors();
  auto pts = torch::from_blob(const_cast<float*>(obs.points.data()), {N, 3}, torch::kFloat).clone();
  *cloud = sample_rows(pts, n, rng).unsqueeze(0);
  *ee = torch::from_blob(const_cast<float*>(obs.ee_pos.data()), {1, E, 3}, torch::kFloat).clone();
}

}  // namespace equivbench::nn
