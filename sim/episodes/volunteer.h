// The scripted volunteer: a pilot (sim/episodes/episode_loop.h) that drives both hands through the
// tasks of the paper with the same fingertip grasping a person uses, along minimum-jerk
// trajectories, planning each move from the cloth it sees (docs/EPISODES.md).
//
// Flattening (paper Sec. 3.2): dropped from a random orientation, then lifted by a random point
// (always, however it landed), grasped at a second by the other hand, stretched, flung and laid
// down, up to 3 times or until coverage reaches 0.9; a garment then nearly flat (coverage 0.7-0.9)
// is smoothed out by one-handed moves of its worst-placed flap; one still short of 0.9 is flung
// up to twice more, each time tidied after (docs/EPISODES.md).
// Folding (paper appendix): the garment starts flat in its T-pose, front up; bimanual
// pick-and-place actions by category rule: a long-sleeved Tshirt folds both sleeves, then the
// trunk (3 actions); short-sleeved Tshirt, Trousers, Top and Skirt fold in half left-right, then
// up-down (2 actions). The seed varies which side moves and where the hands grasp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/random.h"
#include "core/status.h"
#include "sim/cloth/cloth_sim.h"
#include "sim/episodes/episode_loop.h"
#include "sim/garment/garment_generator.h"

namespace vrg {

struct VolunteerOptions {
  Task task = Task::kFolding;
  GarmentOptions garment;  // category, seed (also the volunteer's seed), vertex budget
  // An imported (or pre-made) garment to use instead of generating one from `garment`; its
  // category must equal garment.category. garment.seed still seeds the volunteer.
  std::optional<GarmentAsset> asset;
  ClothSimOptions sim;          // usually DefaultClothSimOptions(garment.category)
  double hand_speed_mps = 0.4;  // mean carrying speed; (0, 3]
  // Folding: hands stop this far short of the mirror image of their grasp points (m). A rigid
  // pinch needs about 5 cm: its patch lands upside down and drags the layer past its place; a
  // hinged one (ClothSimOptions::grasp_hinge) needs none (docs/EPISODES.md); [0, 0.2].
  double place_undershoot_m = 0;
  // Folding a folded stack: 0 carries the grasp points as a single layer's fold is (fold_lift);
  // f > 0 swings them half a turn about the crease, at f times their distance from it at the top
  // of the turn but at most 30 cm above where they were picked up; [0, 1.5].
  double fold_swing = 1.0;
  // Folding a folded stack: its grasp points lie this fraction of the moving side's depth in from
  // its far edge, found near where each hand reaches down (0: on the edge, the farthest top-exposed
  // vertices there); a single layer is taken 4-12 % in (jittered) (docs/EPISODES.md); [0, 0.2].
  double fold_stack_grasp_inset = 0;
  // Folding a folded stack that narrows away from its crease (the far fifth of the moving side is
  // narrower along the line than the near fifth, e.g. a Top's straps and armholes folded down):
  // the grasp points lie f * (1 - far width / near width) of the depth in from the far edge (at
  // most 0.16, at least fold_stack_grasp_inset), on the wide part rather than the narrow end
  // (docs/EPISODES.md); 0 turns this off; [0, 1].
  double fold_stack_taper = 0.3;
  // Folding a single layer (not a stack): f > 0 lifts the grasp points on a quarter turn about the
  // crease to f times their distance from it, above the crease, then lays them down along a
  // straight line onto their targets, so that the layer hangs from the hands and unrolls onto the
  // other half instead of being dragged across it; 0 carries them along the low parabola. 1:
  // straight up over the crease, so a layer hangs clear of what it is laid on; lower (0.35), a
  // Tshirt's second sleeve drags the first 3-9 cm along (docs/EPISODES.md); [0, 1].
  double fold_lift = 1.0;
  // Folding: the two grasp points lie this fraction of the moving side's far edge apart, centred
  // (0.5: at 25 % and 75 % of it), each jittered by up to 10 % of the edge; 0 (default) takes the
  // category's: 0.8 for Trousers, whose first fold lays a 1 m leg whose ends hang beyond closer
  // grasps, 0.5 otherwise, and by the fold rule for a long-sleeved Tshirt's sleeves: the two
  // corners of the cuff, 0.8 apart along it. A Tshirt folded left-right has its lower hand near
  // the hem's corner whatever the spread (docs/EPISODES.md); a value set here applies to every
  // fold; 0 or [0.2, 0.8].
  double fold_grasp_spread = 0;
  // Folding: the share of up-down folds (a long-sleeved Tshirt's trunk too) that move the half
  // whose far edge is the garment's long straight edge: the hem of a Tshirt, Top or Skirt, the
  // waistband of Trousers; the rest move the other half, whose far edge is broken by a neckline,
  // straps or the legs' split. Seeds 0-59, each half drawn as often (0.5): every step within 3 cm
  // in 86 % of short-sleeved Tshirts, 92 % of Tops, 97 % of Skirts folded hem up, 30 %, 67 %, 83 %
  // folded top down; 83 % of Trousers folded waist down, 44 % legs up; [0, 1].
  double fold_wide_edge_share = 1.0;
  // Flattening: the mean speed of the hands while they lay a flung garment down, backwards and
  // down onto the table (m/s); long garments take longer, instead of being dragged; [0.3, 3].
  double fling_lay_speed_mps = 1.2;
  // Flattening: the fling stretches its two points to this fraction of their rest distance; 0
  // (default) takes the category's: 1.0 for Tshirts and Trousers, held by their top edge (a
  // Tshirt's neckline and shoulders sag between the hands at 0.9 and fold over), 0.9 for Tops and
  // Skirts, held by the hem (docs/EPISODES.md); 0 or [0.5, 1.1].
  double fling_stretch = 0;
  Status Check() const;
};

// What every episode starts from, scripted or live (recorder/live_episode.h): the compiled model
// (of `options.asset`, or of the procedural garment), the volunteer's random stream after the
// start placement's draws, and the cloth at that placement. The state points at `model`, so an
// EpisodeStart stays where it was made.
struct EpisodeStart {
  SimModel model;
  Rng rng;
  std::unique_ptr<ClothState> state;
};
// A folding episode refuses a garment that CheckFoldable refuses.
StatusOr<std::unique_ptr<EpisodeStart>> StartEpisode(const VolunteerOptions& options);

// OK when the garment can be folded by the category's rules: it has front and back panels.
Status CheckFoldable(const GarmentAsset& garment);

// The scripted volunteer as the pilot of `state`, the cloth of `model` that the loop steps (from
// StartEpisode, with its `rng`). Its result part: the start coverage, key frames, fold steps.
std::unique_ptr<Pilot> MakeScriptedVolunteer(const VolunteerOptions& options, const SimModel& model,
                                             Rng rng, const ClothState& state);

// Applies "NAME=VALUE" to the volunteer's own options (hand_speed_mps, place_undershoot_m,
// fold_swing, fold_stack_grasp_inset, fold_stack_taper, fold_lift, fold_grasp_spread,
// fold_wide_edge_share, fling_lay_speed_mps, fling_stretch) or else to `sim` (SetClothSimOption);
// checks the result, leaves `options` unchanged on error.
Status SetVolunteerOption(const std::string& assignment, VolunteerOptions* options);

// The simulator options an episode of `task` runs with unless told otherwise: the category's
// (DefaultClothSimOptions), with layers kept kFoldingLayerThicknessM apart when folding, and a
// folded Tshirt's bend_stiffness lowered to kFoldingTshirtBendStiffness.
// - Layers: a fold lays layers on each other at hand speed, and the thinner layer lets a folded
//   stack lie flatter; a fling moves layers past each other at metres per second, where 6 mm let
//   vertices tunnel through a layer (strain and below-table flags), so flattening keeps the 8 mm
//   (docs/EPISODES.md).
// - Bending: a Tshirt's sleeves are tubes; folded at the category's 0.2 their creases stood 3-5 cm
//   high, and the second sleeve lay on the first one's curled cuff. Softer, they lie flat (long
//   sleeves within 3 cm in 23 of 38 episodes, not 1). Flung that soft (0.05), a Tshirt lands
//   crumpled (28 of 40 flattened, not 33), so flattening keeps 0.2 (docs/EPISODES.md).
constexpr double kFoldingLayerThicknessM = 0.006;
constexpr double kFoldingTshirtBendStiffness = 0.03;
ClothSimOptions DefaultEpisodeSimOptions(Category category, Task task);

// Runs one scripted episode: StartEpisode, the scripted volunteer and the episode loop. `runner`
// may be null (plain stepping).
StatusOr<EpisodeResult> RunEpisode(const VolunteerOptions& options,
                                   SubstepRunner* runner = nullptr);

}  // namespace vrg
