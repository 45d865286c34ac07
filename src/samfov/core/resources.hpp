#pragma once
/// @file
/// Where samfov's shipped files are: the folder that holds models/, calib/, datasets/ and tools/
/// (the source tree, or <prefix>/share/samfov of an install). Tools and libraries find their
/// default URDF, scene, gains, camera files and plot scripts through it, so the same code works
/// from a build tree, from an install, and from an install that was moved.

#include <string>

namespace samfov {

/// The data folder. Search order, first hit wins (a hit is a folder that holds models/):
///  1. $SAMFOV_DATA_DIR, when set and not empty (an error if it does not hold models/);
///  2. <folder of the running program>/../share/samfov (an installed, or moved, samfov; first,
///     so that an install inside a build tree, as the package test makes, uses its own files);
///  3. the source tree, when the running program lives in samfov's own build tree;
///  4. <install prefix configured at build time>/share/samfov (programs of other projects);
///  5. the source tree samfov was built from.
/// Throws samfov::Error naming every place it looked. Not for real-time code.
std::string dataDir();

/// dataDir() + "/" + relative, e.g. dataPath("models/sam.urdf").
std::string dataPath(const std::string& relative);

}  // namespace samfov
