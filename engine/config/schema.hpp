// The config schema: one plain struct per TOML table, defaults in code, one line of doc per
// field. Right after each struct, describe() lists its keys with their ranges; the loader
// (config.hpp) reads, checks, overrides and writes configs through those lists only, so a new
// field is one member plus one describe() line.
//
// The defaults are CSRO's configs/default.py values (spec 6.2) and the values all six paper
// configs share (spec 6.1); configs/defaults.toml states the same values (a test keeps the two
// equal). Sizes that are types (net_size, latent_size, obs/act dims) are checked against the
// compiled environment spec by the code that builds the learners, not here.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace csro::config {

// ---- field descriptions -------------------------------------------------------------------

enum class Kind : std::uint8_t { int32, int64, real, boolean, string, int_list, real_list };

struct IntRange {
  std::int64_t lo;
  std::int64_t hi;
};
struct RealRange {
  double lo;
  double hi;
  bool lo_open = false;  // (lo, hi] instead of [lo, hi]
};
struct OneOf {
  std::vector<std::string> options;  // empty = any string
  OneOf(std::initializer_list<const char*> list) : options(list.begin(), list.end()) {}
  explicit OneOf(std::vector<std::string> list) : options(std::move(list)) {}
};
struct Length {
  std::size_t min;
  std::size_t max;
};
// Fields that do not change what a run computes (thread count, output directory) stay out of
// the config hash, so a run resumed with more threads or from a moved directory still matches.
// unless_default: a key added after runs were pinned enters the hash only when it differs from
// its default, so every earlier config keeps its hash (and its run directories stay resumable).
enum class Hash : std::uint8_t { yes, no, unless_default };

// One key of the schema, pointing into a Config instance.
struct Field {
  std::string key;  // "algo.meta_batch"
  Kind kind;
  void* target;
  IntRange ints{0, 0};
  RealRange reals{0.0, 0.0};
  std::vector<std::string> choices;
  Length length{0, 0};
  bool hashed = true;
  bool hashed_unless_default = false;  // Hash::unless_default

  // "integer in [1, 1024]", "one of \"box2d\", \"ode\"", "array of 3 integers in [0, 1e9]" ...
  std::string expected() const;
};

// Collects the fields of one table; describe() below calls add() once per member.
class FieldList {
 public:
  explicit FieldList(std::vector<Field>& out, std::string_view table) : out_(out), table_(table) {}
  void add(std::string_view name, int& v, IntRange r, Hash h = Hash::yes);
  void add(std::string_view name, std::int64_t& v, IntRange r, Hash h = Hash::yes);
  void add(std::string_view name, double& v, RealRange r, Hash h = Hash::yes);
  void add(std::string_view name, bool& v, Hash h = Hash::yes);
  void add(std::string_view name, std::string& v, OneOf choices, Hash h = Hash::yes);
  void add(std::string_view name, std::vector<std::int64_t>& v, Length n, IntRange r,
           Hash h = Hash::yes);
  void add(std::string_view name, std::vector<double>& v, Length n, RealRange r,
           Hash h = Hash::yes);

 private:
  Field& push(std::string_view name, Kind kind, void* target, Hash h);
  std::vector<Field>& out_;
  std::string table_;
};

inline constexpr std::int64_t kBig = 1'000'000'000'000;  // "no practical upper bound"

// ---- [env]: the task family and the facts of its environment (environments.md 1-2) --------

struct EnvConfig {
  std::string name = "";          ///< task family: a robot of envs/robots.hpp ("" = none yet)
  std::string backend = "none";   ///< physics engine, one the env is built for (envs/registry.hpp)
  int n_tasks = 40;               ///< tasks in the family (env_params.n_tasks)
  int n_train_tasks = 30;         ///< meta-training tasks
  int n_eval_tasks = 10;          ///< meta-test tasks
  bool interpolation = true;      ///< test tasks interleaved with training ones (spec 6.3)
  bool randomize_tasks = false;   ///< env_params.randomize_tasks: sample the task parameters
  std::int64_t task_seed = 1234;  ///< seed of the task sampler when randomize_tasks (spec 2.7)
  int max_path_length = 200;      ///< P: episode limit (= max_episode_steps)
  int obs_dim = 0;                ///< S: observation width; 0 = not stated, use the compiled spec
  int act_dim = 0;                ///< A: action width; 0 = not stated, use the compiled spec

  bool operator==(const EnvConfig&) const = default;
};

// "" and the name of every robot in envs/robots.hpp (read in schema.cpp, so that this header
// does not include the envs).
OneOf env_names();

inline void describe(EnvConfig& c, FieldList& f) {
  f.add("name", c.name, env_names());
  // any string here: the CLI checks the (name, backend) pair against the env registry, which
  // knows the backends each env is built for
  f.add("backend", c.backend, {});
  f.add("n_tasks", c.n_tasks, {1, 100'000});
  f.add("n_train_tasks", c.n_train_tasks, {1, 100'000});
  f.add("n_eval_tasks", c.n_eval_tasks, {1, 100'000});
  f.add("interpolation", c.interpolation);
  f.add("randomize_tasks", c.randomize_tasks);
  f.add("task_seed", c.task_seed, {0, 2'147'483'647});
  f.add("max_path_length", c.max_path_length, {1, 1'000'000});
  f.add("obs_dim", c.obs_dim, {0, 65'536});
  f.add("act_dim", c.act_dim, {0, 65'536});
}

// ---- [algo]: CSRO meta-training and meta-testing (spec 2, 3, 5, 6) -------------------------

struct AlgoConfig {
  std::string name = "csro";             ///< learner: a name of engine/learners/registry.hpp
  int latent_size = 20;                  ///< L: task representation width
  int net_size = 256;                    ///< H: hidden width of policy, Q, V and dual critic
  int encoder_size = 200;                ///< hidden width of the context encoder and the CLUB net
  bool use_next_obs_in_context = false;  ///< context rows are [s,a,r,s'] instead of [s,a,r]
  bool club_use_sa = false;              ///< CLUB net reads exactly (s,a)
  int meta_batch = 16;                   ///< T: tasks per meta-batch
  bool mb_replace = false;               ///< draw the meta-batch tasks with replacement
  int num_iterations = 105;              ///< training iterations
  int eval_every = 1;                    ///< meta-test after every this many iterations (code: 1)
  int num_train_steps_per_itr = 1000;    ///< gradient steps per iteration
  int embedding_batch_size = 256;        ///< N: context transitions per task per step
  int batch_size = 256;                  ///< B: RL transitions per task per step
  double discount = 0.99;                ///< gamma
  double reward_scale = 5.0;           ///< multiplies rewards in the Q target (not in the context)
  double soft_target_tau = 0.005;      ///< Polyak rate of the target V
  double policy_lr = 3e-4;             ///< Adam lr of the policy
  double qf_lr = 3e-4;                 ///< Adam lr of Q1 and Q2
  double vf_lr = 3e-4;                 ///< Adam lr of V
  double context_lr = 3e-4;            ///< Adam lr of the context encoder and the CLUB net
  double c_lr = 1e-4;                  ///< Adam lr of the BRAC dual critic
  int c_iter = 3;                      ///< dual-critic steps per training step
  bool use_brac = true;                ///< behaviour regularisation in the policy and V targets
  std::string divergence_name = "kl";  ///< BRAC divergence (dual form)
  double alpha_init = 500.0;           ///< initial BRAC weight alpha
  double alpha_max = 2000.0;           ///< alpha is clipped to [0, alpha_max]
  double alpha_lr = 1.0;               ///< plain gradient step on alpha
  bool train_alpha = true;             ///< dual ascent on alpha towards target_divergence
  double target_divergence = 0.05;     ///< divergence target of the alpha update
  bool use_value_penalty = false;      ///< BRAC penalty in the V target too
  bool true_gradient_penalty = false;  ///< penalise ||dc/da|| (WGAN-GP), not the reference's |c|
  bool max_entropy = true;             ///< keep -log pi in the V target
  double policy_mean_reg_weight = 1e-3;       ///< L2 weight on the policy mean
  double policy_std_reg_weight = 1e-3;        ///< L2 weight on the policy log-std
  double policy_pre_activation_weight = 0.0;  ///< L2 weight on the pre-tanh action
  bool use_focal_cl = true;                   ///< max-MI term (FOCAL distance-metric loss)
  bool use_club = true;                       ///< min-MI term (CLUB upper bound)
  double club_model_loss_weight = 10.0;       ///< w_vd: weight of the CLUB variational fit L_VD
  double club_loss_weight = 25.0;  ///< w_club: weight of L_minMI (the paper's lambda, see configs)
  std::string club_negatives =
      "task";  ///< L_minMI's negative pairs: "task" (within one task, the reference) | "batch"
               ///< (across the meta-batch); csro only (focal and other learners ignore it)
  double z_loss_weight = 10.0;  ///< w_z: weight of L_maxMI
  double kl_lambda = 0.1;       ///< offpearl: weight of the KL of the posterior to the prior
  double kl_prior_std = 0.05;   ///< offpearl: the prior's std s_p (FOCAL/CSRO helper; PEARL uses 1)
  bool allow_backward_z = false;  ///< let RL losses reach the encoder
  int num_steps_per_eval = 600;   ///< E: env steps per meta-test run
  int num_exp_traj_eval = 2;      ///< K: z is first inferred after K*P steps
  int num_evals = 2;              ///< meta-test runs per test task and protocol
  int np_random_steps = -1;       ///< t_r: uniform-action steps of the Np protocol; -1 = E/2

  bool operator==(const AlgoConfig&) const = default;
};

// Every learner's name in engine/learners/registry.hpp (read in schema.cpp, so that this header
// does not include the learners).
OneOf algo_names();

inline void describe(AlgoConfig& c, FieldList& f) {
  f.add("name", c.name, algo_names());
  f.add("latent_size", c.latent_size, {1, 4096});
  f.add("net_size", c.net_size, {1, 16'384});
  f.add("encoder_size", c.encoder_size, {1, 16'384});
  f.add("use_next_obs_in_context", c.use_next_obs_in_context);
  f.add("club_use_sa", c.club_use_sa);
  f.add("meta_batch", c.meta_batch, {1, 1024});
  f.add("mb_replace", c.mb_replace);
  // at least one: a run of 0 iterations has no test returns to report (it wrote "iteration": -1)
  f.add("num_iterations", c.num_iterations, {1, 10'000'000});
  f.add("eval_every", c.eval_every, {1, 10'000'000});
  f.add("num_train_steps_per_itr", c.num_train_steps_per_itr, {1, 100'000'000});
  f.add("embedding_batch_size", c.embedding_batch_size, {1, 1'000'000});
  f.add("batch_size", c.batch_size, {1, 1'000'000});
  f.add("discount", c.discount, {0.0, 1.0});
  f.add("reward_scale", c.reward_scale, {0.0, 1e9, true});
  f.add("soft_target_tau", c.soft_target_tau, {0.0, 1.0, true});
  f.add("policy_lr", c.policy_lr, {0.0, 1.0, true});
  f.add("qf_lr", c.qf_lr, {0.0, 1.0, true});
  f.add("vf_lr", c.vf_lr, {0.0, 1.0, true});
  f.add("context_lr", c.context_lr, {0.0, 1.0, true});
  f.add("c_lr", c.c_lr, {0.0, 1.0, true});
  f.add("c_iter", c.c_iter, {1, 1000});
  f.add("use_brac", c.use_brac);
  f.add("divergence_name", c.divergence_name, {"kl"});
  f.add("alpha_init", c.alpha_init, {0.0, 1e9});
  f.add("alpha_max", c.alpha_max, {0.0, 1e9});
  f.add("alpha_lr", c.alpha_lr, {0.0, 1e9});
  f.add("train_alpha", c.train_alpha);
  f.add("target_divergence", c.target_divergence, {0.0, 1e9});
  f.add("use_value_penalty", c.use_value_penalty);
  f.add("true_gradient_penalty", c.true_gradient_penalty);
  f.add("max_entropy", c.max_entropy);
  f.add("policy_mean_reg_weight", c.policy_mean_reg_weight, {0.0, 1e9});
  f.add("policy_std_reg_weight", c.policy_std_reg_weight, {0.0, 1e9});
  f.add("policy_pre_activation_weight", c.policy_pre_activation_weight, {0.0, 1e9});
  f.add("use_focal_cl", c.use_focal_cl);
  f.add("use_club", c.use_club);
  f.add("club_model_loss_weight", c.club_model_loss_weight, {0.0, 1e9});
  f.add("club_loss_weight", c.club_loss_weight, {0.0, 1e9});
  // added after runs were pinned: in the hash only when not "task" (issue 15)
  f.add("club_negatives", c.club_negatives, {"task", "batch"}, Hash::unless_default);
  f.add("z_loss_weight", c.z_loss_weight, {0.0, 1e9});
  f.add("kl_lambda", c.kl_lambda, {0.0, 1e9});
  f.add("kl_prior_std", c.kl_prior_std, {0.0, 1e9, true});
  f.add("allow_backward_z", c.allow_backward_z);
  f.add("num_steps_per_eval", c.num_steps_per_eval, {1, 100'000'000});
  f.add("num_exp_traj_eval", c.num_exp_traj_eval, {0, 1'000'000});
  f.add("num_evals", c.num_evals, {1, 1'000'000});
  f.add("np_random_steps", c.np_random_steps, {-1, 100'000'000});
}

// ---- [data]: which offline transitions exist and which are loaded (spec 7.1-7.2) -----------

struct DataConfig {
  std::string dir =
      "";              ///< collection folder (datasets/, behavior/, collect.csv); "" = the run dir
  bool sample = true;  ///< load the stochastic rollouts (trj_evalsample), not eval
  int n_trj = 50;      ///< trajectories loaded per behaviour checkpoint
  std::vector<std::int64_t> train_epoch{100'000, 1'000'000,
                                        50'000};  ///< checkpoint labels [start, stop, step)
  std::vector<std::int64_t> eval_epoch{100'000, 1'000'000, 50'000};  ///< same, for the test tasks
  int replay_buffer_size = 200'000;  ///< capacity of each task's buffer

  bool operator==(const DataConfig&) const = default;
};

inline void describe(DataConfig& c, FieldList& f) {
  f.add("dir", c.dir, {}, Hash::no);
  f.add("sample", c.sample);
  f.add("n_trj", c.n_trj, {1, 1'000'000});
  f.add("train_epoch", c.train_epoch, {3, 3}, {0, kBig});
  f.add("eval_epoch", c.eval_epoch, {3, 3}, {0, kBig});
  f.add("replay_buffer_size", c.replay_buffer_size, {1, 1'000'000'000});
}

// ---- [collect]: one SAC behaviour agent per task (spec 7.1, Yarats' pytorch_sac) -----------

struct CollectConfig {
  std::int64_t seed = 0;   ///< root of the collection's RNG streams (not util.seed)
  int hidden_size = 1024;  ///< width of the actor and critic hidden layers
  int hidden_layers = 2;   ///< hidden layers of the actor and of each critic
  double lr = 1e-4;        ///< Adam lr of actor, critics and log-temperature
  std::vector<double> adam_betas{0.9, 0.999};  ///< Adam (beta1, beta2)
  int batch_size = 1024;                       ///< SAC minibatch
  double discount = 0.99;                      ///< SAC gamma
  double init_temperature = 0.1;               ///< initial entropy temperature
  double target_entropy_per_dim = -1.0;        ///< target entropy = this * A (-A in the recipe)
  double critic_tau = 0.005;                   ///< Polyak rate of the target critics
  int critic_target_update_every = 2;          ///< steps between target-critic updates
  int actor_update_every = 1;                  ///< steps between actor (and temperature) updates
  double log_std_min = -5.0;                   ///< actor log-std range, mapped from tanh
  double log_std_max = 2.0;                    ///< actor log-std range, mapped from tanh
  std::int64_t total_steps = 1'000'000;        ///< env steps per behaviour agent
  std::int64_t seed_steps = 50'000;            ///< leading uniform-random steps
  std::int64_t eval_every = 50'000;            ///< checkpoint/rollout label spacing
  std::int64_t replay_capacity = 1'000'000;    ///< SAC replay buffer size
  int det_eval_episodes = 20;                  ///< deterministic rollouts per checkpoint (trj_eval)
  int sample_eval_episodes = 50;  ///< stochastic rollouts per checkpoint (trj_evalsample)

  bool operator==(const CollectConfig&) const = default;
};

inline void describe(CollectConfig& c, FieldList& f) {
  f.add("hidden_size", c.hidden_size, {1, 16'384});
  f.add("hidden_layers", c.hidden_layers, {1, 16});
  f.add("lr", c.lr, {0.0, 1.0, true});
  f.add("adam_betas", c.adam_betas, {2, 2}, {0.0, 1.0});
  f.add("batch_size", c.batch_size, {1, 1'000'000});
  f.add("discount", c.discount, {0.0, 1.0});
  f.add("init_temperature", c.init_temperature, {0.0, 1e9, true});
  f.add("target_entropy_per_dim", c.target_entropy_per_dim, {-1e6, 1e6});
  f.add("critic_tau", c.critic_tau, {0.0, 1.0, true});
  f.add("critic_target_update_every", c.critic_target_update_every, {1, 1'000'000});
  f.add("actor_update_every", c.actor_update_every, {1, 1'000'000});
  f.add("log_std_min", c.log_std_min, {-100.0, 100.0});
  f.add("log_std_max", c.log_std_max, {-100.0, 100.0});
  f.add("seed", c.seed, {0, kBig});
  f.add("total_steps", c.total_steps, {1, kBig});
  f.add("seed_steps", c.seed_steps, {0, kBig});
  f.add("eval_every", c.eval_every, {1, kBig});
  f.add("replay_capacity", c.replay_capacity, {1, kBig});
  f.add("det_eval_episodes", c.det_eval_episodes, {0, 1'000'000});
  f.add("sample_eval_episodes", c.sample_eval_episodes, {0, 1'000'000});
}

// ---- [util]: process settings (the CLI's --seed, --threads, --out land here) ---------------

struct UtilConfig {
  std::int64_t seed = 0;         ///< root of every RNG stream (seed, purpose, task)
  int threads = 2;               ///< worker threads; results do not depend on it
  int checkpoint_every = 1;      ///< iterations between training checkpoints (resume points)
  std::string out_dir = "runs";  ///< run directory: resolved config, data, checkpoints, results

  bool operator==(const UtilConfig&) const = default;
};

inline void describe(UtilConfig& c, FieldList& f) {
  f.add("seed", c.seed, {0, kBig});
  f.add("threads", c.threads, {1, 64}, Hash::no);
  f.add("checkpoint_every", c.checkpoint_every, {1, 10'000'000}, Hash::no);
  f.add("out_dir", c.out_dir, {}, Hash::no);
}

// ---- [corro]: the CORRO learner (../shared/spec/baselines.md section 4) -----------------------
// Read only with algo.name = "corro". Every key is Hash::unless_default (added after other
// learners' runs were pinned). The net widths are compiled (learners/corro/corro_learner.hpp):
// one size for every env, the largest of CORRO's own configs (4.6), as 4.7 proposes.

struct CorroConfig {
  std::string negatives =
      "generative";         ///< stage 2 negatives: CVAE prior samples, or reward_randomize
  double reward_std = 0.5;  ///< sigma_r of reward_randomize (4.3)
  std::string aggregator =
      "selfattn";            ///< z from the N embeddings: selfattn (softmax of w.e + b) | mean
  int encoder_hidden = 128;  ///< H_e of the transition encoder (compiled)
  int cvae_hidden = 128;     ///< H_c (compiled)
  int cvae_latent = 64;      ///< Z_c (compiled)
  double cvae_beta = 0.2;    ///< weight of the CVAE's KL term (4.2)
  double cvae_lr = 3e-4;
  int cvae_batch = 128;
  double cvae_epochs = 100;      ///< passes over the pooled training transitions
  int nce_batch = 64;            ///< b queries per InfoNCE update (4.3)
  int nce_negatives = 16;        ///< M negatives per query
  double nce_temperature = 0.1;  ///< tau
  double encoder_lr = 3e-4;
  std::int64_t nce_updates =
      -1;  ///< -1: as many as the RL stage's updates (CORRO's 200k = 1000 x 200)
  double aggregator_lr = 3e-4;  ///< Adam on the aggregator's (w, b), through L_Q only (4.4)

  bool operator==(const CorroConfig&) const = default;
};

inline void describe(CorroConfig& c, FieldList& f) {
  constexpr Hash h = Hash::unless_default;
  f.add("negatives", c.negatives, {"generative", "reward_randomize"}, h);
  f.add("reward_std", c.reward_std, {0.0, 1e9}, h);
  f.add("aggregator", c.aggregator, {"selfattn", "mean"}, h);
  f.add("encoder_hidden", c.encoder_hidden, {1, 16'384}, h);
  f.add("cvae_hidden", c.cvae_hidden, {1, 16'384}, h);
  f.add("cvae_latent", c.cvae_latent, {1, 4096}, h);
  f.add("cvae_beta", c.cvae_beta, {0.0, 1e9}, h);
  f.add("cvae_lr", c.cvae_lr, {0.0, 1.0, true}, h);
  f.add("cvae_batch", c.cvae_batch, {1, 1024}, h);
  f.add("cvae_epochs", c.cvae_epochs, {0.0, 1e9}, h);
  f.add("nce_batch", c.nce_batch, {1, 128}, h);
  f.add("nce_negatives", c.nce_negatives, {1, 32}, h);
  f.add("nce_temperature", c.nce_temperature, {0.0, 1e9, true}, h);
  f.add("encoder_lr", c.encoder_lr, {0.0, 1.0, true}, h);
  f.add("nce_updates", c.nce_updates, {-1, kBig}, h);
  f.add("aggregator_lr", c.aggregator_lr, {0.0, 1.0, true}, h);
}

// ---- the whole config ----------------------------------------------------------------------

struct Config {
  EnvConfig env;
  AlgoConfig algo;
  CorroConfig corro;
  DataConfig data;
  CollectConfig collect;
  UtilConfig util;

  bool operator==(const Config&) const = default;
};

// Table names in file order.
inline constexpr std::string_view kTables[] = {"env", "algo", "corro", "data", "collect", "util"};

// Every field of `c`, in file order (table by table, members in declaration order).
std::vector<Field> fields_of(Config& c);

}  // namespace csro::config
