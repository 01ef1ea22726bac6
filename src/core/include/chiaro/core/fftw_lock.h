// chiaro — the one lock around FFTW's planner.
//
// FFTW's plan creation and destruction are not thread safe, across the whole process:
// every stage that makes plans (soften's convolver, motion's excitations) must hold
// this same mutex while it does. Executing a plan needs no lock.
#pragma once

#include <mutex>

namespace chiaro {

std::mutex& fftw_planner_mutex();

}  // namespace chiaro
