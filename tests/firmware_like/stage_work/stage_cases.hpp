// The measured cases of the frame pipeline's stages, as a table: each case is a name, one line of what it
// stresses, an unmeasured `prepare` (reset the input the call consumes), the measured `run` (the stage's call
// and nothing else) and a `check` of the outcome, so a case that no longer does what its name claims (the marker
// cap not reached, the singularity not hit, the robot not filling the screen) fails instead of silently
// measuring something easier.
//
// Names are "<stage>.<case>" and match bounds.toml. To add a case (e.g. a whole frame once the loop's frame
// function exists): put its inputs in StageFixtures and append one StageCase in make_stage_cases().
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace arkin::stage_work {

struct StageFixtures;  // models, workspaces, frames and poses, built at start-up (stage_cases.cpp)

// Start-up: loads the models (relative to `source_dir`, the repository root), renders the synthetic frames,
// allocates every workspace. nullptr and `error` on a problem.
std::unique_ptr<StageFixtures, void (*)(StageFixtures*)> make_stage_fixtures(const std::string& source_dir,
                                                                             std::string* error);

struct StageCase {
  std::string name;                    // "detect.marker_cap"
  std::string what;                    // what the input stresses
  std::function<void()> prepare;       // unmeasured, before every run (may be empty)
  std::function<void()> run;           // the measured call: no heap, bounded
  std::function<std::string()> check;  // after the measured run: "" when the case did what it claims
};

// Every case, in a fixed order (stages in pipeline order, the typical case first in each).
std::vector<StageCase> make_stage_cases(StageFixtures& fixtures);

}  // namespace arkin::stage_work
