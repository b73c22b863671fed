#include <pntfuse/measurement_processor.hpp>
#include <pntfuse/state_block.hpp>

#include <stdexcept>

namespace pntfuse {

const char* to_string(PluginKind kind) {
  switch (kind) {
    case PluginKind::state_block: return "state_block";
    case PluginKind::measurement_processor: return "measurement_processor";
    case PluginKind::fusion_strategy: return "fusion_strategy";
  }
  return "unknown";
}

Plugin::~Plugin() = default;
void Plugin::attach(PluginContext context) { context_ = std::move(context); }

InertialErrorModel::~InertialErrorModel() = default;
StateBlock::~StateBlock() = default;
MeasurementProcessor::~MeasurementProcessor() = default;

namespace {
class NullLogger final : public Logger {
 public:
  void log(LogLevel, const std::string&) const override {}
  bool enabled(LogLevel) const override { return false; }
};
}  // namespace

Logger::~Logger() = default;
const Logger& null_logger() {
  static const NullLogger logger;
  return logger;
}

std::vector<NoiseTerm> StateBlock::initial_covariance_terms() const {
  return {NoiseTerm{"initial", initial_covariance()}};
}

std::optional<ContinuousModel> StateBlock::continuous_model(const NavSolution&) const {
  return std::nullopt;
}

DiscreteDynamics StateBlock::generate_dynamics(const NavSolution& reference, double t_from_s,
                                               double t_to_s, bool split_noise) const {
  const std::optional<ContinuousModel> model = continuous_model(reference);
  if (!model)
    throw std::logic_error("state block '" + label() +
                           "' has no continuous model and does not override generate_dynamics");
  return discretize(*model, t_to_s - t_from_s, split_noise);
}

}  // namespace pntfuse
