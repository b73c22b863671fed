#include <pntfuse/sensor_helpers.hpp>

#include <algorithm>

namespace pntfuse {

namespace {

int find_state(const BlockInfo& block, const std::string& name) {
  const auto it = std::find(block.state_names.begin(), block.state_names.end(), name);
  return it == block.state_names.end() ? -1 : static_cast<int>(it - block.state_names.begin());
}

Index3 find_group(const BlockInfo& block, const char* prefix, const char* const (&axes)[3]) {
  Index3 out{};
  for (int i = 0; i < 3; ++i) out[i] = find_state(block, std::string(prefix) + axes[i]);
  return out;
}

bool complete(const Index3& index) {
  return std::all_of(index.begin(), index.end(), [](int i) { return i >= 0; });
}

std::string block_list(const PluginContext& context) {
  std::string out;
  for (const BlockInfo& b : context.blocks) out += (out.empty() ? "" : ", ") + b.label;
  return out.empty() ? "(none configured)" : out;
}

}  // namespace

InsStates resolve_ins_block(const ConfigNode& config, const PluginContext& context, unsigned needs) {
  const BlockInfo* block = nullptr;
  if (config.has("ins_block")) {
    const std::string label = config.string("ins_block");
    for (const BlockInfo& b : context.blocks)
      if (b.label == label) block = &b;
    if (!block)
      config.fail("ins_block", "unknown state block label '" + label + "', expected one of: " +
                                   block_list(context));
  } else {
    for (const BlockInfo& b : context.blocks) {
      if (!b.inertial) continue;
      if (block)
        config.fail("ins_block", "several inertial state blocks ('" + block->label + "', '" +
                                     b.label + "'): name one with ins_block");
      block = &b;
    }
    if (!block) config.fail("ins_block", "no inertial state block configured; add one or set ins_block");
  }
  static const char* const ned[3] = {"n", "e", "d"};
  static const char* const xyz[3] = {"x", "y", "z"};
  InsStates s;
  s.label = block->label;
  s.size = static_cast<int>(block->state_names.size());
  s.pos = find_group(*block, "pos_", ned);
  s.vel = find_group(*block, "vel_", ned);
  s.tilt = find_group(*block, "tilt_", ned);
  s.gyro_bias = find_group(*block, "gyro_bias_", xyz);
  if (!complete(s.gyro_bias)) s.gyro_bias = {-1, -1, -1};
  const auto require = [&](unsigned need, const Index3& index, const char* names) {
    if ((needs & need) && !complete(index))
      config.fail("ins_block", "state block '" + s.label + "' lacks the states " + names);
  };
  require(kPosition, s.pos, "pos_n pos_e pos_d");
  require(kVelocity, s.vel, "vel_n vel_e vel_d");
  require(kTilt, s.tilt, "tilt_n tilt_e tilt_d");
  return s;
}

NamedState resolve_named_block(const ConfigNode& config, const std::string& key,
                               const PluginContext& context, const std::string& state) {
  NamedState out;
  out.label = config.string(key);
  for (const BlockInfo& b : context.blocks) {
    if (b.label != out.label) continue;
    out.index = find_state(b, state);
    if (out.index < 0)
      config.fail(key, "state block '" + out.label + "' has no state named '" + state + "'");
    out.block_size = static_cast<int>(b.state_names.size());
    return out;
  }
  config.fail(key, "unknown state block label '" + out.label + "', expected one of: " +
                       block_list(context));
}

Eigen::Vector3d gather(const Eigen::VectorXd& x, const Index3& index) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    if (index[i] >= 0) out[i] = x[index[i]];
  return out;
}

Eigen::Vector3d optional_vector3(const ConfigNode& config, const std::string& key) {
  return config.has(key) ? Eigen::Vector3d(config.vector(key, 3)) : Eigen::Vector3d::Zero();
}

void add_gaussian_noise(const Eigen::Ref<const Eigen::VectorXd>& sigma, Rng& rng, Eigen::Ref<Eigen::VectorXd> z) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index i = 0; i < sigma.size(); ++i) z[i] += sigma[i] * normal(rng);
}

void add_gaussian_noise(double sigma, Rng& rng, Eigen::Ref<Eigen::VectorXd> z) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Eigen::Index i = 0; i < z.size(); ++i) z[i] += sigma * normal(rng);
}

void set_measurement(const MeasurementProcessor& processor, const Measurement& measurement,
                     const NavSolution& reference, const Eigen::VectorXd& x_touched, MeasurementModel& model) {
  if (measurement.z.size() == 0) {
    model.z.resize(0);
    model.h.resize(0);
    return;
  }
  model.z = measurement.z;
  processor.measurement_function(reference, x_touched, x_touched, model.h);
}

}  // namespace pntfuse
