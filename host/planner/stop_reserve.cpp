#include "stop_reserve.hpp"

#include <algorithm>
#include <deque>
#include <optional>

extern "C" {
#include "rig_playback.h"
}

namespace rig {

namespace {

// The plan's samples from the one generator, made as the stops ask for them and dropped
// once no stop can read them again: a stop from sample k reads k - 1 .. k - 1 + its
// samples ahead, so only the longest stop's samples are held, not the plan's.
class StopWindow {
public:
    explicit StopWindow(const Plan &plan)
        : samples_(plan.task.arm, plan.path, plan.law, plan.task.sample_period) {}
    struct Held {
        Sample sample;
        rig_pos q[RIG_MAX_JOINTS]; // as push_sample queues it
    };
    const Held &at(std::size_t k) {
        while (first_ + held_.size() <= k) {
            Held h{};
            if (auto r = samples_.next(h.sample); !r)
                error_ = r.error();
            for (int j = 0; j < 3; ++j)
                h.q[j] = rig_pos_from_rad(h.sample.q[j]);
            held_.push_back(h);
        }
        return held_[k - first_];
    }
    void drop_before(std::size_t k) {
        for (; first_ < k && !held_.empty(); ++first_)
            held_.pop_front();
    }
    std::size_t count() const { return samples_.count(); }
    const std::optional<Error> &error() const { return error_; }
    static const rig_pos *source(void *window, std::uint32_t k) {
        return static_cast<StopWindow *>(window)->at(k).q;
    }

private:
    SampleGenerator samples_;
    std::deque<Held> held_; // samples first_ .. first_ + held_.size() - 1
    std::size_t first_ = 0;
    std::optional<Error> error_;
};

} // namespace

Expected<StopReserves> stop_reserves(const Plan &plan) {
    StopWindow window(plan);
    const double limits[3] = {plan.claimed_limits[0], plan.claimed_limits[1],
                              plan.claimed_limits[2]};
    rig_playback initialized;
    rig_playback_init(&initialized, 3, plan.task.sample_period, limits);
    const auto count = static_cast<std::uint32_t>(window.count());
    // Both stops from each sample in one pass over the samples.
    const float shares[2] = {1.0f, RIG_PLAYBACK_GENTLE_STOP};
    rig_stop_need worst[2] = {{0, 0, 0}, {0, 0, 0}};
    StopReserve out[2];
    // rig_playback_stop_need's loop over the streamed samples: the worst stop, and its
    // distance while its samples are held.
    for (std::uint32_t k = 1; k + 1u < count; ++k) {
        window.drop_before(k - 1u);
        for (int i = 0; i < 2; ++i) {
            const rig_stop_need need = rig_playback_stop_from(StopWindow::source, &window, count,
                                                              k, &initialized, shares[i]);
            if (!rig_stop_need_worse(&need, &worst[i]))
                continue;
            worst[i] = need;
            // Along the polyline of the tool positions the stop passes; it ends short of the
            // last sample it reads (the window), so this is an upper bound by at most a few
            // samples.
            out[i].distance = 0;
            const std::size_t last = std::min(std::size_t(count) - 1,
                                              std::size_t(need.from_sample) + need.samples_ahead);
            for (std::size_t j = need.from_sample; j < last; ++j)
                out[i].distance += (window.at(j + 1).sample.p - window.at(j).sample.p).norm();
        }
    }
    if (window.error())
        return *window.error();
    for (int i = 0; i < 2; ++i) {
        out[i].samples_ahead = worst[i].samples_ahead > 0 ? worst[i].samples_ahead : 1;
        out[i].ticks = worst[i].ticks;
        out[i].from_sample = worst[i].from_sample;
    }
    return StopReserves{out[0], out[1]};
}

Expected<bool> attach_stop_reserve(Plan &plan) {
    auto reserves = stop_reserves(plan);
    if (!reserves)
        return reserves.error();
    const StopReserve &stop = reserves->full, &gentle = reserves->gentle;
    plan.stop_time = stop.ticks * plan.task.sample_period;
    plan.stop_distance = stop.distance;
    plan.stop_from_sample = stop.from_sample;
    plan.stop_samples = gentle.samples_ahead;
    plan.gentle_stop_time = gentle.ticks * plan.task.sample_period;
    plan.gentle_stop_distance = gentle.distance;
    return true;
}

} // namespace rig
