#pragma once
// Input replay files: scripted keyboard/mouse input so tests (and demos) drive the simulator exactly.
//
// One event per line, `FRAME EVENT ARGS...`, FRAME = the frame number (0-based) at whose start the
// event applies (frame-stamped rather than wall-clock-stamped, so a replay gives the same result at any
// frame rate); '#' starts a comment. Events:
//   FRAME key_down NAME        hold a key (W A S D Q E R F T G Z X B, LEFT RIGHT UP DOWN, SHIFT, CTRL)
//   FRAME key_up NAME          release it
//   FRAME key NAME             press and release (one frame)
//   FRAME mouse X Y            move the cursor to window pixel (X, Y)
//   FRAME button B down|up     mouse button 0 left, 1 right, 2 middle
//   FRAME scroll DY            wheel
//   FRAME screenshot PATH      write the window to PATH (PNG) at the end of this frame
//   FRAME pose NAME            select a pose preset (rest, arms_raised_90, ...; needs a rig)
//   FRAME mapping MODE         sphere | hull | inverse
//   FRAME breath_period S      breathing period in seconds (B toggles breathing; under a replay time
//                              advances 1/30 s per frame)
//   FRAME quit                 close the window after this frame
#include <string>
#include <vector>

#include "sonovox/result.h"

namespace sonovox::sim {

struct ReplayEvent {
  int frame = 0;
  std::string type;   // key_down, key_up, key, mouse, button, scroll, screenshot, pose, mapping, breath_period, quit
  std::string name;   // key name / button action / path / pose / mapping mode
  double x = 0, y = 0;
  int button = 0;
  int line = 0;
};

Result<std::vector<ReplayEvent>> parse_replay(const std::string& text, const std::string& origin);
Result<std::vector<ReplayEvent>> load_replay(const std::string& path);

}  // namespace sonovox::sim
