#pragma once
// Recording one episode (scenario and every step) and drawing it as the paper's Fig. 4: square
// map, black obstacles, a red (enlarged) target, circled blue start positions and one coloured
// trajectory per agent. Plain SVG text, no dependency.

#include <cstdint>
#include <string>
#include <vector>

#include "spa/core/config_io.hpp"
#include "spa/core/policy.hpp"
#include "spa/core/types.hpp"
#include "spa/flocking/flocking_env.hpp"

namespace spa {

/// One recorded step, after the move.
struct TraceStep {
  AgentArray observations;  ///< [n, obs_dim] what the policy acted on (before the move)
  AgentArray positions;     ///< [n, 2] px
  AgentArray velocities;    ///< [n, 2] px/step
  AgentArray actions;       ///< [n, 2] the policy's actions in the normalised box, before clipping
  AgentArray reward_terms;  ///< [n, kNumRewardTerms] unweighted
  Eigen::ArrayXd rewards;   ///< [n] weighted
  Outcome outcome = Outcome::kRunning;
};

/// A whole episode: the scenario drawn by reset(seed) and every step.
struct EpisodeTrace {
  std::uint64_t seed = 0;
  std::string policy;              ///< the policy's name
  double map_size_px = 0.0;
  double unit_px = 0.0;
  double agent_radius_px = 0.0;
  double target_size_px = 0.0;     ///< side of the target square
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  ///< px
  AgentArray start_positions;      ///< [n, 2] px
  AgentArray disc_centres;         ///< [num_discs, 2] px
  Eigen::ArrayXd disc_radii;       ///< [num_discs] px
  AgentArray square_centres;       ///< [num_squares, 2] px
  Eigen::ArrayXd square_half_sides;  ///< [num_squares] px
  std::vector<TraceStep> steps;
  Outcome outcome = Outcome::kRunning;

  int length() const { return static_cast<int>(steps.size()); }
};

/// Plays one episode of `policy` on `env` from reset(seed) to its end and records it.
EpisodeTrace record_episode(FlockingEnv& env, Policy& policy, std::uint64_t seed);

/// Everything in the trace; lengths in px, reward terms in the order of reward_term_names().
Json to_json(const EpisodeTrace& trace);

struct RenderOptions {
  double map_px = 540.0;           ///< drawn side of the map, SVG px
  double margin_px = 24.0;         ///< space around the map, SVG px
  std::string title;               ///< above the map; none when empty
  bool caption = true;             ///< outcome and length below the map
  double target_marker_px = 10.0;  ///< drawn side of the target (enlarged, as in the paper), SVG px
  double start_circle_px = 7.0;    ///< radius of the circle around each start, SVG px
  double line_width_px = 1.6;      ///< trajectory stroke width, SVG px
  /// Trajectory colours by agent (the paper's green, purple, orange, then more); cycled.
  std::vector<std::string> agent_colours = {"#2ca02c", "#8e44ad", "#ff7f0e", "#1f77b4",
                                            "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
};

/// One episode as a standalone SVG document.
std::string render_svg(const EpisodeTrace& trace, const RenderOptions& options = RenderOptions{});

/// Two episodes side by side in one SVG (e.g. two policies on one seed, as in Fig. 4 (a), (b)).
/// options.title goes above both; each panel gets its own title, by default "(a) <policy>".
std::string render_svg_side_by_side(const EpisodeTrace& left, const EpisodeTrace& right,
                                    const RenderOptions& options = RenderOptions{},
                                    const std::string& left_title = "",
                                    const std::string& right_title = "");

}  // namespace spa
