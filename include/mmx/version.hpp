#pragma once

namespace mmx {
/// Semantic version of the project, e.g. "0.1.0".
const char* versionString();
/// `git describe` of the source tree at configure time ("unknown" outside git).
const char* gitRevision();
}  // namespace mmx
