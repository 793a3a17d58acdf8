// `oops render`: pictures of the snake's gait like the paper's Figure 1. A program is run on a
// snake task as `oops exec` runs it; a picture is taken of the landed snake and each time an
// ApplyForces comes to rest, labelled with the ApplyForces' address (ip) and the nose's distance
// from where it was after landing; the pictures are tiled into one PNG (the filmstrip). A video
// can record the whole motion at a fixed frame rate of simulated time.
#pragma once

#include <string>

#include "run/exec.hpp"

namespace oops::render {

struct RenderOptions {
  std::string png;                // the filmstrip ("": none)
  std::string video;              // the video, .mp4 or .gif ("": none)
  int width = 480, height = 320;  // one picture: a snapshot or a video frame
  int columns = 5;                // snapshots a row in the filmstrip
  size_t max_snapshots = 40;  // more: the filmstrip shows the first max_snapshots - 1 and the last
  int fps = 25;               // video frames a second
  double speed = 1;           // simulated seconds a second of video
};

struct RenderResult {
  ExecOutcome outcome;
  size_t snapshots = 0;  // taken: the landed pose and one per completed ApplyForces
  size_t shown = 0;      // of them in the filmstrip
  int video_frames = 0;
  double simulated_s = 0;  // simulated time of the motion
};

// Throws the Error render_snake would for the outputs of `opt`: the PNG cannot be written, the
// video has no known format, ffmpeg is missing, ... (checked before anything is drawn).
void check_outputs(const RenderOptions& opt);

// Runs the program of `s` on instance n of `family` (a snake family: throws Error otherwise) for
// at most max_time units and writes the pictures `opt` asks for. Checks first that the outputs can
// be written (and that ffmpeg is there for a video); every failure is an Error naming the file or
// what is missing, and leaves no partial output file behind.
RenderResult render_snake(const Experiment& x, const ProgramSetup& s, size_t family, int64_t n,
                          Time max_time, const RenderOptions& opt);

}  // namespace oops::render
