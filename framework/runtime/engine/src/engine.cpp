#include <pntfuse/runtime/engine.hpp>

#include <pntfuse/kalman.hpp>

#include <boost/math/distributions/chi_squared.hpp>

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
  if (is_symmetric(M)) return;  // finite and symmetric, in one pass
  if (!M.allFinite()) fail(" has non-finite entries");
  fail(" is not symmetric");
}

// source == "<label>.<name>", without building the string (checked every epoch).
bool is_qualified(const std::string& source, const std::string& label, const std::string& name) {
  return source.size() == label.size() + 1 + name.size() && source.compare(0, label.size(), label) == 0 &&
         source[label.size()] == '.' && source.compare(label.size() + 1, name.size(), name) == 0;
}

// Joint nonlinear propagation: each nonlinear block's propagate_state() on its slice, the Φ
// slice for the others, about the interval of the current joint model.
class JointPropagation final : public VectorFunction {
 public:
  JointPropagation(const StateLayout& layout, const std::vector<std::shared_ptr<const StateBlock>>& blocks,
                   const Eigen::MatrixXd& Phi)
      : layout_(layout), blocks_(blocks), Phi_(Phi), x_from_(blocks.size()), x_to_(blocks.size()) {
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const BlockSlice& s = layout.blocks()[b];
      if (call_plugin(s.who, [&] { return blocks[b]->has_nonlinear_dynamics(); })) nonlinear_.push_back(b);
      x_from_[b].resize(s.size);
    }
  }
  bool any() const { return !nonlinear_.empty(); }
  void set_interval(const NavSolution& reference, double t_from_s, double t_to_s) {
    reference_ = &reference;
    t_from_s_ = t_from_s;
    t_to_s_ = t_to_s;
  }

  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& y) const override {
    const int n = layout_.num_states();
    if (x.size() != n)
      throw std::invalid_argument("joint propagate: state has " + std::to_string(x.size()) +
                                  " entries, expected " + std::to_string(n));
    y.noalias() = Phi_ * x;  // block-diagonal: the linear blocks' part
    for (std::size_t b : nonlinear_) {
      const BlockSlice& s = layout_.blocks()[b];
      x_from_[b] = x.segment(s.offset, s.size);
      call_plugin(s.who, [&] {
        blocks_[b]->propagate_state(*reference_, t_from_s_, t_to_s_, x_from_[b], x_to_[b]);
      });
      if (x_to_[b].size() != s.size)
        throw PluginCallError(s.who + ": propagate_state returned " + std::to_string(x_to_[b].size()) +
                              " states, expected " + std::to_string(s.size));
      y.segment(s.offset, s.size) = x_to_[b];
    }
  }

 private:
  const StateLayout& layout_;
  const std::vector<std::shared_ptr<const StateBlock>>& blocks_;
  const Eigen::MatrixXd& Phi_;  // joint Φ
  std::vector<std::size_t> nonlinear_;
  const NavSolution* reference_ = nullptr;
  double t_from_s_ = 0.0, t_to_s_ = 0.0;
  mutable std::vector<Eigen::VectorXd> x_from_, x_to_;  // per block
};

// A processor's nonlinear h over the joint state: gathers its touched states, calls the
// plugin's measurement_function() about the update's reference and estimate, checks the size.
class JointMeasurementFunction final : public VectorFunction {
 public:
  JointMeasurementFunction(const StateLayout& layout, std::size_t processor, const MeasurementProcessor& plugin,
                           const Eigen::VectorXd& x_hat)
      : layout_(layout), processor_(processor), plugin_(plugin), x_hat_(x_hat) {}
  void set_model(const NavSolution& reference, Eigen::Index m) {
    reference_ = &reference;
    m_ = m;
  }

  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& y) const override {
    const ProcessorSlice& slice = layout_.processors()[processor_];
    if (x.size() != layout_.num_states())
      throw std::invalid_argument("h_of_x: state has " + std::to_string(x.size()) + " entries, expected " +
                                  std::to_string(layout_.num_states()));
    layout_.gather(processor_, x, touched_);
    call_plugin(slice.who, [&] { plugin_.measurement_function(*reference_, x_hat_, touched_, y); });
    if (y.size() != m_)
      throw PluginCallError(slice.who + ": measurement_function returned " + std::to_string(y.size()) +
                            " entries, expected " + std::to_string(m_));
  }

 private:
  const StateLayout& layout_;
  std::size_t processor_;
  const MeasurementProcessor& plugin_;
  const Eigen::VectorXd& x_hat_;  // the touched estimate the model was generated about
  const NavSolution* reference_ = nullptr;
  Eigen::Index m_ = 0;
  mutable Eigen::VectorXd touched_;
};

// Per processor: the touched estimate, the plugin's model (the joint one itself when the
// processor's touched states are the whole state in order), the joint update, its h function.
struct ProcessorWorkspace {
  ProcessorWorkspace(const StateLayout& layout, std::size_t processor, const MeasurementProcessor& plugin)
      : h_of_x(layout, processor, plugin, x_touched) {}
  Eigen::VectorXd x_touched;
  MeasurementModel model;
  FusionEngine::Update update;
  JointMeasurementFunction h_of_x;
  bool nonlinear = false;  // the plugin has a measurement_function()
  double gate_probability = 0.0;  // 0: no gate
  std::vector<double> gate_threshold_by_rows;  // χ² quantile for m dof at index m (0: not yet computed)
  InnovationGate gate;
};

// The χ² quantile of the gate's probability for m degrees of freedom (computed once per m).
double gate_threshold(ProcessorWorkspace& work, Eigen::Index m) {
  const auto k = static_cast<std::size_t>(m);
  if (work.gate_threshold_by_rows.size() <= k) work.gate_threshold_by_rows.resize(k + 1, 0.0);
  double& threshold = work.gate_threshold_by_rows[k];
  if (threshold == 0.0)
    threshold = boost::math::quantile(boost::math::chi_squared(static_cast<double>(m)), work.gate_probability);
  return threshold;
}

}  // namespace

struct FusionEngine::Impl {
  std::shared_ptr<const StateLayout> layout;
  std::vector<std::shared_ptr<const StateBlock>> blocks;
  std::vector<std::shared_ptr<const MeasurementProcessor>> processors;
  std::shared_ptr<FusionStrategy> strategy;
  std::string strategy_who;
  std::vector<std::string> update_who;  // per processor: "<strategy>, update from '<processor>'"
  DiscreteDynamics joint;               // N x N, allocated once; off-diagonal blocks stay zero
  std::vector<DiscreteDynamics> block_dynamics;  // per block: the plugin's workspace
  std::vector<int> term_block;          // block index of each joint.Qd_terms entry
  Eigen::MatrixXd term_sum;             // N x N workspace: Σ of a block's Qd terms (top-left corner)
  std::unique_ptr<JointPropagation> joint_propagation;
  std::vector<std::unique_ptr<ProcessorWorkspace>> processor_work;  // stable addresses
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
  I.term_sum = Eigen::MatrixXd::Zero(n, n);
  for (const BlockSlice& slice : I.layout->blocks()) {
    DiscreteDynamics d;
    d.Phi = Eigen::MatrixXd::Zero(slice.size, slice.size);
    d.Qd = Eigen::MatrixXd::Zero(slice.size, slice.size);
    I.block_dynamics.push_back(std::move(d));
  }
  I.joint_propagation = std::make_unique<JointPropagation>(*I.layout, I.blocks, I.joint.Phi);
  for (std::size_t p = 0; p < I.processors.size(); ++p) {
    const ProcessorSlice& slice = I.layout->processors()[p];
    I.update_who.push_back(I.strategy_who + ", update from '" + slice.label + "'");
    auto work = std::make_unique<ProcessorWorkspace>(*I.layout, p, *I.processors[p]);
    work->x_touched.resize(slice.n_touched);
    work->nonlinear = call_plugin(slice.who, [&] { return I.processors[p]->has_measurement_function(); });
    I.processor_work.push_back(std::move(work));
  }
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
  const DiscreteDynamics& joint = joint_dynamics(reference, t_from_s, t_to_s, split_noise);
  call_plugin(impl_->strategy_who, [&] { impl_->strategy->propagate(joint); });
  return joint;
}

const DiscreteDynamics& FusionEngine::joint_dynamics(const NavSolution& reference, double t_from_s, double t_to_s,
                                                     bool split_noise) {
  Impl& I = *impl_;
  const int n = I.layout->num_states();
  std::size_t k = 0;  // next joint Qd term
  for (std::size_t b = 0; b < I.blocks.size(); ++b) {
    const BlockSlice& slice = I.layout->blocks()[b];
    DiscreteDynamics& d = I.block_dynamics[b];
    call_plugin(slice.who, [&] { I.blocks[b]->generate_dynamics(reference, t_from_s, t_to_s, split_noise, d); });
    if (d.Phi.rows() != slice.size || d.Phi.cols() != slice.size)
      throw PluginCallError(slice.who + ": Phi is " + shape(d.Phi) + ", expected " + std::to_string(slice.size) +
                            " x " + std::to_string(slice.size));
    if (!d.Phi.allFinite()) throw PluginCallError(slice.who + ": Phi has non-finite entries");
    require_covariance(slice.who, "Qd", d.Qd, slice.size);
    I.joint.Phi.block(slice.offset, slice.offset, slice.size, slice.size) = d.Phi;
    I.joint.Qd.block(slice.offset, slice.offset, slice.size, slice.size) = d.Qd;

    if (split_noise) {
      auto sum = I.term_sum.topLeftCorner(slice.size, slice.size);
      sum.setZero();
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
  }
  I.joint.Qd_terms.resize(k);
  I.term_block.resize(k);

  if (I.joint_propagation->any()) {
    I.joint_propagation->set_interval(reference, t_from_s, t_to_s);
    I.joint.propagate = I.joint_propagation.get();
  }
  return I.joint;
}

const FusionEngine::Update* FusionEngine::update(std::size_t processor_index, const Measurement& measurement,
                                                 const NavSolution& reference) {
  Impl& I = *impl_;
  ProcessorWorkspace& work = *I.processor_work.at(processor_index);
  I.layout->gather(processor_index, I.strategy->estimate(), work.x_touched);
  const MeasurementModel* joint = joint_model(processor_index, measurement, reference, work.x_touched);
  if (!joint) return nullptr;
  if (work.gate_probability > 0.0 && joint->z.size() != 0) {
    work.gate.nis_threshold = gate_threshold(work, joint->H.rows());
    work.update.rejected = !call_plugin(I.update_who[processor_index],
                                        [&] { return I.strategy->update(*joint, work.update.result, work.gate); });
    work.update.nis = work.gate.nis;
  } else {
    call_plugin(I.update_who[processor_index], [&] { I.strategy->update(*joint, work.update.result); });
    work.update.rejected = false;
  }
  return &work.update;
}

const MeasurementModel* FusionEngine::joint_model(std::size_t processor_index, const Measurement& measurement,
                                                  const NavSolution& reference, const Eigen::VectorXd& x_touched) {
  Impl& I = *impl_;
  const ProcessorSlice& slice = I.layout->processors().at(processor_index);
  const MeasurementProcessor& processor = *I.processors[processor_index];
  ProcessorWorkspace& work = *I.processor_work[processor_index];
  MeasurementModel& joint = work.update.joint_model;
  // With identity routing the plugin writes the joint model itself.
  MeasurementModel& model = slice.identity_routing ? joint : work.model;
  if (&x_touched != &work.x_touched) work.x_touched = x_touched;  // h_of_x linearizes about it
  if (!call_plugin(slice.who, [&] { return processor.generate_model(measurement, reference, work.x_touched, model); }))
    return nullptr;

  const std::string& who = slice.who;
  const Eigen::Index m = model.H.rows();
  if (m == 0) throw PluginCallError(who + ": H has no rows");
  if (model.H.cols() != slice.n_touched)
    throw PluginCallError(who + ": H is " + shape(model.H) + ", expected " + std::to_string(m) + " x " +
                          std::to_string(slice.n_touched) + " (the states of the blocks in block_labels())");
  if (!model.H.allFinite()) throw PluginCallError(who + ": H has non-finite entries");
  require_covariance(who, "R", model.R, m);
  if (model.z.size() != 0 && model.z.size() != m)
    throw PluginCallError(who + ": z has " + std::to_string(model.z.size()) + " entries, H has " +
                          std::to_string(m) + " rows");
  if (model.h.size() != 0 && model.h.size() != m)
    throw PluginCallError(who + ": h has " + std::to_string(model.h.size()) + " entries, H has " +
                          std::to_string(m) + " rows");
  if (model.z.size() != 0 && model.h.size() == 0) throw PluginCallError(who + ": z is given but h is empty");
  if (!model.z.allFinite() || !model.h.allFinite()) throw PluginCallError(who + ": z or h has non-finite entries");

  if (!slice.identity_routing) {
    joint.z = model.z;
    joint.h = model.h;
    joint.R = model.R;
    joint.H.setZero(m, I.layout->num_states());
    int col = 0;
    for (const Segment& s : slice.segments) {
      joint.H.middleCols(s.joint_offset, s.size) = model.H.middleCols(col, s.size);
      col += s.size;
    }
  }
  if (work.nonlinear) {
    work.h_of_x.set_model(reference, m);
    joint.h_of_x = &work.h_of_x;
  } else {
    joint.h_of_x = nullptr;
  }
  return &joint;
}

void FusionEngine::set_gate(std::size_t processor_index, double probability) {
  if (!(probability > 0.0 && probability < 1.0))
    throw std::invalid_argument("gate probability must be in (0, 1), got " + std::to_string(probability));
  ProcessorWorkspace& work = *impl_->processor_work.at(processor_index);
  work.gate_probability = probability;
  work.gate_threshold_by_rows.clear();
}

Eigen::VectorXd FusionEngine::touched_estimate(std::size_t processor_index) const {
  Eigen::VectorXd out;
  impl_->layout->gather(processor_index, impl_->strategy->estimate(), out);
  return out;
}

}  // namespace pntfuse::runtime
