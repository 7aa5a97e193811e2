#pragma once
// The photic executable's allocation of big blocks in transparent huge pages (aligned types
// too), the freed ones it keeps for reuse, and malloc's thresholds (cli/huge_pages.cpp).

namespace photic {

// Whether big blocks freed are kept for reuse (off at the start). Off while a scene is loaded
// and prepared, so that what the loader and the mesh's build free goes back to the system as
// before (the process's peak stays what it was), and on for the frames, whose layers then
// serve the next frame's. Turning it off frees the blocks kept.
void keepFreedBlocks(bool on);

// malloc's thresholds for the blocks below those (cli/huge_pages.cpp): called first thing in
// main.
void tuneMalloc();

// After a scene is loaded and prepared: gives malloc's freed heap memory back to the system
// (malloc_trim) when there is more than 16 MB of it, and keeps it, already faulted in, for the
// frames otherwise. Returns whether it trimmed.
bool releaseFreedHeap();

// The process's resident set (/proc/self/status's VmRSS), bytes; 0 where /proc is not there.
double residentBytes();

}  // namespace photic
