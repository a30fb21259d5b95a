// A source that writes a file directly: lint.OutputsThroughAtomicFile must refuse a tree
// holding it (lint.AWriteOutsideAtomicFileFails).
#include <fstream>

void save() { std::ofstream("out.txt") << "half a file if interrupted\n"; }
