// The tracking run of thesis chapter 5: real scenes with several people, a colour appearance
// term and layered environment models.
//
// Per tracked subject (capture.toml [[subjects]]) an estimator of its own and a learned colour
// per surface triangle (observe::TriangleColours), first from the subject's initial pose in the
// run's first frame, then refined from the estimates every few frames (5.1.2). Every frame:
//  * layers (--layers, 5.2): I_B from the cameras' blocking polygons (or the simulated scene's
//    occluder boxes), I_H from the people's learned colours, Eq. 5.5-5.9: foreground that looks
//    like nobody (a door, a carried box, a chair) is filtered out and blocked, an occluder
//    blocks the model only where no human-looking foreground is in front of it;
//  * several people (5.3.4): the subjects are estimated one after another, each against the
//    layers plus the rendered models of the others (this frame's estimate for those already
//    done, the last one for the rest) as dynamic occluders, ordered by depth per camera: a
//    person in front blocks everything it covers, one behind only what does not look like the
//    person being estimated;
//  * appearance (--appearance, 5.1): the colour term for the head (observe::ColourShapeError).
// Outputs: one folder per subject (out/<subject>/ with the files of track/tracker.h but the
// checkpoint) when there are several, the files in out/ for one; overlays (--overlays) draw every
// person in a colour of its own into out/overlays/. One checkpoint.bin in out/ holds every
// person's particle set (io::SceneCheckpoint), written after the last person of each frame: the
// frame's commit point. --resume continues from it: every person's estimates, rows and estimator
// state are restored as a one-person run's, and the colour models, which are cumulative, are
// learned again from the refine frames already tracked at the poses they were learned at, so
// that a resumed run equals an uninterrupted one (docs/run-files.md).
#pragma once

#include <filesystem>
#include <functional>

#include "umbra/io/capture.h"
#include "umbra/track/tracker.h"

namespace umbra::track {

// Whether Track() hands the run to TrackScene: several subjects tracked, --appearance or
// --layers.
bool UsesSceneTracker(const io::Capture& capture, const TrackOptions& options);

// Runs it. Refuses, before any work starts, what Track() refuses, plus: a subject without a shape
// or an initial pose, an unknown or repeated --subjects name, --appearance or --layers on a
// capture without colour images, --save-graph with several people (each person learns a graph of
// their own, saved in their folder) and --resume with --motion-model; with --resume, a
// checkpoint of other subjects (or of a one-person run), a subject's folder gone and a run.json
// of other settings.
// `progress` is called after every frame (after its checkpoint) with the last subject's result.
TrackSummary TrackScene(const io::Capture& capture, const std::filesystem::path& out,
                        const TrackOptions& options,
                        const std::function<void(const FrameReport&)>& progress = {});

// The colours of the people in overlays and pictures (BGR), person k gets colour k % size.
const std::vector<cv::Scalar>& PersonColours();

}  // namespace umbra::track
