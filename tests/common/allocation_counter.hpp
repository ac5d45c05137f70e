#pragma once
// Counts the heap allocations of the whole test program: allocation_counter.cpp replaces the
// global operator new (in its own translation unit, so that the compiler sees no mismatched
// new / free pairs), which lets tests check that a real-time function does not allocate.

namespace safemanip::test {

/// Calls of the global operator new so far.
long allocationCount() noexcept;

}  // namespace safemanip::test
