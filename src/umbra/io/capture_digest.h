// A content digest of a capture, so that a resumed run can tell that the recording it continues
// is still the one it began with (run.json key capture_digest; docs/run-files.md). The path alone
// does not tell: simulating again into the same folder, or copying other frames over it, keeps
// the path and changes what the checkpoint was computed from.
#pragma once

#include <string>

#include "umbra/io/capture.h"

namespace umbra::io {

// 16 hex digits of a 64-bit FNV-1a hash over what a run of the frames start..start+count-1 reads:
// the bytes of capture.toml, of every calibration file (each camera's and the rig file) and of
// the subjects' shape files; and, for each camera's images, silhouettes (the run's frames) and
// background clip (all its frames): of an image sequence, the size of every frame file of the
// range and the bytes of its first and last file; of a video, its size and its first and last
// MiB. Cheap on long recordings (one stat per frame file plus a few MB read), it sees a
// re-simulated or replaced recording, not a single middle frame rewritten with the same size.
// A file that is missing enters as missing (ValidateCapture refuses those before a run).
std::string CaptureDigest(const Capture& capture, int start, int count);

}  // namespace umbra::io
