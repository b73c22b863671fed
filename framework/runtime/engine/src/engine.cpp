#include <pntfuse/runtime/engine.hpp>

#include <pntfuse/kalman.hpp>

#include <algorithm>
#include <utility>

namespace pntfuse::runtime {
namespace {

std::string shape(const Eigen::MatrixXd& M) {
  return std::to_string(M.rows()) + " x " + std::to_string(M.cols());
}

// Throws PluginCallError unless M is a finite, symmetric n x n matrix. `what` names M, with
// " '<term>'" appended when `term` is given (built only on failure: this runs every epoch).
void require_covariance(const std::string& who, const char* what, const Eigen::MatrixXd& M, Eigen::Index n,
                        const std::string* term = nullptr) {
  auto fail = [&](const std::string& problem) {
    throw PluginCallError(who + ": " + what + (term ? " '" + *term + "'" : std::string()) + problem);
  };
  if (M.rows() != n || M.cols() != n)
    fail(" is " + shape(M) + ", expected " + std::to_string(n) + " x " + std::to_string(n));
  if (!M.allFinite()) fail(" has non-finite entries");
  if (!is_symmetric(M)) fail(" is not symmetric");
}

// source == "<label>.<name>", without building the string (checked every epoch).
bool is_qualified(const std::string& source, const std::string& label, const std::string& name) {
  return source.size() == label.size() + 1 + name.size() && source.compare(0, label.size(), label) == 0 &&
         source[label.size()] == '.' && source.compare(label.size() + 1, name.size(), name) == 0;
}

// Joint nonlinear propagation: each block's own function on its slice, Φ-slice for the others.
struct JointPropagation {
  const StateLayout* layout = nullptr;
  const Eigen::MatrixXd* Phi = nullptr;  // joint Φ
  std::vector<std::function<Eigen::VectorXd(const Eigen::VectorXd&)>> block_propagate;  // empty: Φ

  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const {
    const int n = layout->num_states();
    if (x.size() != n)
      throw std::invalid_argument("joint propagate: state has " + std::to_string(x.size()) +
                                  " entries, expected " + std::to_string(n));
    Eigen::VectorXd out(n);
    for (std::size_t b = 0; b < layout->blocks().size(); ++b) {
      const BlockSlice& s = layout->blocks()[b];
      if (!block_propagate[b]) {
        out.segment(s.offset, s.size).noalias() =
            Phi->block(s.offset, s.offset, s.size, s.size) * x.segment(s.offset, s.size);
        continue;
      }
      Eigen::VectorXd y = call_plugin(s.who, [&] { return block_propagate[b](x.segment(s.offset, s.size)); });
      if (y.size() != s.size)
        throw PluginCallError(s.who + ": propagate returned " + std::to_string(y.size()) +
                              " states, expected " + std::to_string(s.size));
      out.segment(s.offset, s.size) = y;
    }
    return out;
  }
};

// A processor's nonlinear h over the joint state: gathers its touched states, calls the
// plugin's h_of_x, checks the size.
struct JointMeasurementFunction {
  const StateLayout* layout = nullptr;
  std::size_t processor = 0;
  const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>* h_of_x = nullptr;
  Eigen::Index m = 0;

  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const {
    const ProcessorSlice& slice = layout->processors()[processor];
    if (x.size() != layout->num_states())
      throw std::invalid_argument("h_of_x: state has " + std::to_string(x.size()) + " entries, expected " +
                                  std::to_string(layout->num_states()));
    Eigen::VectorXd touched;
    layout->gather(processor, x, touched);
    Eigen::VectorXd y = call_plugin(slice.who, [&] { return (*h_of_x)(touched); });
    if (y.size() != m)
      throw PluginCallError(slice.who + ": h_of_x returned " + std::to_string(y.size()) + " entries, expected " +
                            std::to_string(m));
    return y;
  }
};

}  // namespace

struct FusionEngine::Impl {
  std::shared_ptr<const StateLayout> layout;
  std::vector<std::shared_ptr<const StateBlock>> blocks;
  std::vector<std::shared_ptr<const MeasurementProcessor>> processors;
  std::shared_ptr<FusionStrategy> strategy;
  std::string strategy_who;
  std::vector<std::string> update_who;  // per processor: "<strategy>, update from '<processor>'"
  DiscreteDynamics joint;               // N x N, allocated once; off-diagonal blocks stay zero
  std::vector<int> term_block;          // block index of each joint.Qd_terms entry
  Eigen::MatrixXd term_sum;             // workspace: Σ of a block's Qd terms
  JointPropagation joint_propagation;
  // Per-update workspaces, reused: the touched estimate, the plugin's h_of_x, the joint update.
  Eigen::VectorXd x_touched;
  std::vector<std::function<Eigen::VectorXd(const Eigen::VectorXd&)>> h_of_x;  // per processor
  Update update;
};

FusionEngine::FusionEngine(std::vector<std::shared_ptr<const StateBlock>> blocks,
                           std::vector<std::shared_ptr<const MeasurementProcessor>> processors,
                           std::shared_ptr<FusionStrategy> strategy)
    : FusionEngine(std::make_shared<const StateLayout>(blocks, processors), blocks, processors,
                   std::move(strategy)) {}

FusionEngine::FusionEngine(std::shared_ptr<const StateLayout> layout,
                           std::vector<std::shared_ptr<const StateBlock>> blocks,
                           std::vector<std::shared_ptr<const MeasurementProcessor>> processors,
                           std::shared_ptr<FusionStrategy> strategy)
    : impl_(std::make_shared<Impl>()) {
  Impl& I = *impl_;
  if (!layout || layout->blocks().size() != blocks.size() || layout->processors().size() != processors.size())
    throw std::invalid_argument("fusion engine: the state layout does not match the plugins");
  if (!strategy) throw std::invalid_argument("fusion engine: no fusion strategy");
  if (strategy->num_states() != 0)
    throw std::invalid_argument("fusion engine: the fusion strategy already holds states");
  I.layout = std::move(layout);
  I.strategy = std::move(strategy);
  I.strategy_who = plugin_who(I.strategy->label().empty() ? "strategy" : I.strategy->label(),
                              PluginKind::fusion_strategy);
  I.blocks = std::move(blocks);
  I.processors = std::move(processors);
  const int n = I.layout->num_states();

  for (std::size_t b = 0; b < I.blocks.size(); ++b) {
    const BlockSlice& slice = I.layout->blocks()[b];
    const Eigen::MatrixXd P0 = call_plugin(slice.who, [&] { return I.blocks[b]->initial_covariance(); });
    require_covariance(slice.who, "initial covariance", P0, slice.size);
    call_plugin(I.strategy_who,
                [&] { I.strategy->add_block(slice.label, Eigen::VectorXd::Zero(slice.size), P0); });
  }
  I.joint.Phi = Eigen::MatrixXd::Zero(n, n);
  I.joint.Qd = Eigen::MatrixXd::Zero(n, n);
  I.joint_propagation.layout = I.layout.get();
  I.joint_propagation.Phi = &I.joint.Phi;
  I.joint_propagation.block_propagate.resize(I.blocks.size());
  I.h_of_x.resize(I.processors.size());
  for (const ProcessorSlice& slice : I.layout->processors())
    I.update_who.push_back(I.strategy_who + ", update from '" + slice.label + "'");
}

const StateLayout& FusionEngine::layout() const { return *impl_->layout; }
int FusionEngine::num_states() const { return impl_->layout->num_states(); }
const std::vector<std::string>& FusionEngine::state_names() const { return impl_->layout->state_names(); }
int FusionEngine::block_offset(std::size_t block_index) const {
  return impl_->layout->blocks().at(block_index).offset;
}
const std::vector<std::shared_ptr<const StateBlock>>& FusionEngine::blocks() const { return impl_->blocks; }
const std::vector<std::shared_ptr<const MeasurementProcessor>>& FusionEngine::processors() const {
  return impl_->processors;
}
FusionStrategy& FusionEngine::strategy() { return *impl_->strategy; }
const FusionStrategy& FusionEngine::strategy() const { return *impl_->strategy; }

std::vector<NoiseTerm> FusionEngine::initial_covariance_terms() const {
  const Impl& I = *impl_;
  const int n = I.layout->num_states();
  std::vector<NoiseTerm> out;
  for (std::size_t b = 0; b < I.blocks.size(); ++b) {
    const BlockSlice& slice = I.layout->blocks()[b];
    const std::vector<NoiseTerm> terms =
        call_plugin(slice.who, [&] { return I.blocks[b]->initial_covariance_terms(); });
    for (const NoiseTerm& term : terms) {
      require_covariance(slice.who, "initial covariance term", term.Q, slice.size, &term.source);
      NoiseTerm joint{slice.label + "." + term.source, Eigen::MatrixXd::Zero(n, n)};
      joint.Q.block(slice.offset, slice.offset, slice.size, slice.size) = term.Q;
      out.push_back(std::move(joint));
    }
  }
  return out;
}

const DiscreteDynamics& FusionEngine::propagate(const NavSolution& reference, double t_from_s, double t_to_s,
                                                bool split_noise) {
  Impl& I = *impl_;
  const int n = I.layout->num_states();
  bool nonlinear = false;
  std::size_t k = 0;  // next joint Qd term
  for (std::size_t b = 0; b < I.blocks.size(); ++b) {
    const BlockSlice& slice = I.layout->blocks()[b];
    DiscreteDynamics d = call_plugin(slice.who, [&] {
      return I.blocks[b]->generate_dynamics(reference, t_from_s, t_to_s, split_noise);
    });
    if (d.Phi.rows() != slice.size || d.Phi.cols() != slice.size)
      throw PluginCallError(slice.who + ": Phi is " + shape(d.Phi) + ", expected " + std::to_string(slice.size) +
                            " x " + std::to_string(slice.size));
    if (!d.Phi.allFinite()) throw PluginCallError(slice.who + ": Phi has non-finite entries");
    require_covariance(slice.who, "Qd", d.Qd, slice.size);
    I.joint.Phi.block(slice.offset, slice.offset, slice.size, slice.size) = d.Phi;
    I.joint.Qd.block(slice.offset, slice.offset, slice.size, slice.size) = d.Qd;

    if (split_noise) {
      Eigen::MatrixXd& sum = I.term_sum;
      sum.setZero(slice.size, slice.size);
      for (const NoiseTerm& term : d.Qd_terms) {
        require_covariance(slice.who, "Qd term", term.Q, slice.size, &term.source);
        sum += term.Q;
        if (k == I.joint.Qd_terms.size()) {
          I.joint.Qd_terms.push_back(NoiseTerm{{}, Eigen::MatrixXd::Zero(n, n)});
          I.term_block.push_back(static_cast<int>(b));
        } else if (I.term_block[k] != static_cast<int>(b)) {
          I.joint.Qd_terms[k].Q.setZero();
          I.term_block[k] = static_cast<int>(b);
        }
        std::string& source = I.joint.Qd_terms[k].source;
        if (!is_qualified(source, slice.label, term.source)) source = slice.label + "." + term.source;
        I.joint.Qd_terms[k].Q.block(slice.offset, slice.offset, slice.size, slice.size) = term.Q;
        ++k;
      }
      const double tol = 1e-6 * d.Qd.cwiseAbs().maxCoeff() + 1e-300;
      if ((sum - d.Qd).cwiseAbs().maxCoeff() > tol) throw PluginCallError(slice.who + ": Qd_terms do not sum to Qd");
    }
    nonlinear = nonlinear || static_cast<bool>(d.propagate);
    I.joint_propagation.block_propagate[b] = std::move(d.propagate);
  }
  I.joint.Qd_terms.resize(k);
  I.term_block.resize(k);

  if (nonlinear) {
    I.joint.propagate = [jp = &I.joint_propagation](const Eigen::VectorXd& x) { return (*jp)(x); };
  } else {
    I.joint.propagate = nullptr;
  }
  call_plugin(I.strategy_who, [&] { I.strategy->propagate(I.joint); });
  return I.joint;
}

const FusionEngine::Update* FusionEngine::update(std::size_t processor_index, const Measurement& measurement,
                                                 const NavSolution& reference) {
  Impl& I = *impl_;
  const ProcessorSlice& slice = I.layout->processors().at(processor_index);
  const MeasurementProcessor& processor = *I.processors[processor_index];
  I.layout->gather(processor_index, I.strategy->estimate(), I.x_touched);
  std::optional<MeasurementModel> model = call_plugin(
      slice.who, [&] { return processor.generate_model(measurement, reference, I.x_touched); });
  if (!model) return nullptr;

  const std::string& who = slice.who;
  const Eigen::Index m = model->H.rows();
  if (m == 0) throw PluginCallError(who + ": H has no rows");
  if (model->H.cols() != slice.n_touched)
    throw PluginCallError(who + ": H is " + shape(model->H) + ", expected " + std::to_string(m) + " x " +
                          std::to_string(slice.n_touched) + " (the states of the blocks in block_labels())");
  if (!model->H.allFinite()) throw PluginCallError(who + ": H has non-finite entries");
  require_covariance(who, "R", model->R, m);
  if (model->z.size() != 0 && model->z.size() != m)
    throw PluginCallError(who + ": z has " + std::to_string(model->z.size()) + " entries, H has " +
                          std::to_string(m) + " rows");
  if (model->h.size() != 0 && model->h.size() != m)
    throw PluginCallError(who + ": h has " + std::to_string(model->h.size()) + " entries, H has " +
                          std::to_string(m) + " rows");
  if (model->z.size() != 0 && model->h.size() == 0) throw PluginCallError(who + ": z is given but h is empty");
  if (!model->z.allFinite() || !model->h.allFinite()) throw PluginCallError(who + ": z or h has non-finite entries");

  MeasurementModel& joint = I.update.joint_model;
  joint.z.swap(model->z);
  joint.h.swap(model->h);
  joint.R.swap(model->R);
  if (slice.identity_routing) {
    joint.H.swap(model->H);
  } else {
    joint.H.setZero(m, I.layout->num_states());
    int col = 0;
    for (const Segment& s : slice.segments) {
      joint.H.middleCols(s.joint_offset, s.size) = model->H.middleCols(col, s.size);
      col += s.size;
    }
  }
  if (model->h_of_x) {
    I.h_of_x[processor_index] = std::move(model->h_of_x);
    joint.h_of_x = JointMeasurementFunction{I.layout.get(), processor_index, &I.h_of_x[processor_index], m};
  } else {
    joint.h_of_x = nullptr;
  }
  I.update.result = call_plugin(I.update_who[processor_index], [&] { return I.strategy->update(joint); });
  return &I.update;
}

Eigen::VectorXd FusionEngine::touched_estimate(std::size_t processor_index) const {
  Eigen::VectorXd out;
  impl_->layout->gather(processor_index, impl_->strategy->estimate(), out);
  return out;
}

}  // namespace pntfuse::runtime
