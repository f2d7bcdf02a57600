#pragma once
// Counts malloc calls made by code statically linked into the test executable (the dcalnet
// libraries and the Eigen code they instantiate). Shared libraries are not counted.
namespace dcalnet::test {
long malloc_count();
}  // namespace dcalnet::test
