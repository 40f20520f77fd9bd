#!/usr/bin/env bash
# The [comedi] table of device files (docs/device-file.md): the example parses, and bad fields
# are refused with the file, line, field and value (exit 2), before any card is opened.
# Usage: test_comedi_device_file.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
source=$2
play=$build/host/apps/rig-play
example=$source/examples/pci6229_device.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# shellcheck source=../host/check.sh
. "$source/tests/host/check.sh"

"$build/host/apps/rig-fixture" "$work/plan.rtd" >/dev/null
edit() {  # edit NAME SED-SCRIPT: a copy of the example
  sed "$2" "$example" >"$work/$1.toml"
}
edit unknown 's/^sign = /sgn = /'
edit bad_sign 's/^sign = \[1, -1, 1\]/sign = [1, 2, 1]/'
edit short 's/^ao_channels = \[0, 1, 2\]/ao_channels = [0, 1]/'
edit negative_channel 's/^ai_channels = \[0, 1, 2\]/ai_channels = [0, -1, 2]/'
edit zero_scale 's/^ai_volts_per_rad = \[3.0, 3.0, 3.0\]/ai_volts_per_rad = [3.0, 0.0, 3.0]/'
edit position_mode 's/^output_mode = "velocity"/output_mode = "position"/'
edit feedback_word 's/^feedback = "analog"/feedback = "resolver"/'
edit counter_without_scale 's/^feedback = "analog"/feedback = "counter"/'
edit missing_device 's|^device = "/dev/comedi0"|device = "/dev/comedi9"|'

# The example parses whole ([comedi] included); --print-position on the simulated servo
# needs no card.
check example_parses 0 "joint 3: 1.2" "$play" "$work/plan.rtd" -d "$example" --print-position
check unknown_field 2 "pci6229_device|unknown.toml:[0-9]+:[0-9]+: \[comedi\]: unknown field 'sgn'" \
  "$play" "$work/plan.rtd" -d "$work/unknown.toml"
check sign_is_one_or_minus_one 2 "bad_sign.toml:[0-9]+:[0-9]+: \[comedi\]: field 'sign' must hold 1 or -1, got 2" \
  "$play" "$work/plan.rtd" -d "$work/bad_sign.toml"
check one_channel_per_joint 2 "short.toml:[0-9]+:[0-9]+: \[comedi\]: field 'ao_channels' must be an array of one value per joint \(3\)" \
  "$play" "$work/plan.rtd" -d "$work/short.toml"
check channels_are_indices 2 "negative_channel.toml:[0-9]+:[0-9]+: \[comedi\]: field 'ai_channels' must hold integers from 0 to 65535, got -1" \
  "$play" "$work/plan.rtd" -d "$work/negative_channel.toml"
check scale_nonzero 2 "zero_scale.toml:[0-9]+:[0-9]+: \[comedi\]: field 'ai_volts_per_rad' must hold finite nonzero numbers, got 0" \
  "$play" "$work/plan.rtd" -d "$work/zero_scale.toml"
check velocity_mode_only 2 "position_mode.toml:[0-9]+:[0-9]+: \[comedi\]: .*output_mode must be \"velocity\"" \
  "$play" "$work/plan.rtd" -d "$work/position_mode.toml"
check feedback_kind 2 "feedback_word.toml:[0-9]+:[0-9]+: \[comedi\]: field 'feedback' must be one of analog, counter, got 'resolver'" \
  "$play" "$work/plan.rtd" -d "$work/feedback_word.toml"
check counter_needs_scale 2 "counter_without_scale.toml:[0-9]+:[0-9]+: \[comedi\]: missing field 'counts_per_rad'" \
  "$play" "$work/plan.rtd" -d "$work/counter_without_scale.toml"
# On a machine without the card (this one: no Comedi in its kernel) the device is named.
check card_named 2 "/dev/comedi9: cannot open the Comedi device: ENOENT" \
  "$play" "$work/plan.rtd" -d "$work/missing_device.toml" --hal comedi
finish_checks
