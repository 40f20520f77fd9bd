#include "stop_reserve.hpp"

#include <algorithm>
#include <vector>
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
        : samples_(plan.task.arm, plan.path, plan.law, plan.task.sample_period),
          ring_(64) {}
    struct Held {
        rig_pos q[RIG_MAX_JOINTS]; // as push_sample queues it
        Vec3 p;                    // the tool position, for the stop's distance
    };
    // Sample k (k >= first_): in a ring of a power of two slots (an index is a mask, the stop
    // asks for some hundred samples every tick), doubled when a stop reads further ahead.
    const Held &at(std::size_t k) {
        if (k < next_)
            return ring_[k & (ring_.size() - 1)];
        while (next_ <= k) {
            if (next_ - first_ == ring_.size())
                grow();
            Sample x;
            if (auto r = samples_.next(x); !r && !error_)
                error_ = r.error();
            Held &h = ring_[next_ & (ring_.size() - 1)];
            for (int j = 0; j < 3; ++j)
                h.q[j] = rig_pos_from_rad(x.q[j]);
            h.p = x.p;
            ++next_;
        }
        return ring_[k & (ring_.size() - 1)];
    }
    // Between stops: samples before k are not read again, and no pointer into a ring the
    // last stop outgrew is left.
    void drop_before(std::size_t k) {
        first_ = std::max(first_, std::min(k, next_));
        retired_.clear();
    }
    std::size_t count() const { return samples_.count(); }
    const std::optional<Error> &error() const { return error_; }
    static const rig_pos *source(void *window, std::uint32_t k) {
        return static_cast<StopWindow *>(window)->at(k).q;
    }

private:
    void grow() {
        std::vector<Held> bigger(2 * ring_.size());
        for (std::size_t i = first_; i < next_; ++i)
            bigger[i & (bigger.size() - 1)] = ring_[i & (ring_.size() - 1)];
        // The stop under way holds pointers into the old ring (its window): kept until it ends.
        retired_.push_back(std::move(ring_));
        ring_ = std::move(bigger);
    }
    SampleGenerator samples_;
    std::vector<Held> ring_;  // samples first_ .. next_ - 1, sample i at i mod ring_.size()
    std::vector<std::vector<Held>> retired_;
    std::size_t first_ = 0, next_ = 0;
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
                out[i].distance += (window.at(j + 1).p - window.at(j).p).norm();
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
