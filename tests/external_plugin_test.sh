#!/usr/bin/env bash
# Installs sphlab into a temporary prefix, builds examples/external_plugin against it, loads
# the library from a scene and from --plugin, and checks the models' effect on a run.
# usage: external_plugin_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"; source="$2"
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > /dev/null
cp -r "$source/examples/external_plugin" "$work/example"
cmake -S "$work/example" -B "$work/example/build" -DCMAKE_PREFIX_PATH="$work/prefix" > /dev/null
cmake --build "$work/example/build" > /dev/null
sphlab="$work/prefix/bin/sphlab"
lib="$work/example/build/libsphlab_example_models.so"

# Listed by `sphlab plugins` once loaded, with their parameters.
# (output to files first: grep -q would close the pipe early, and pipefail would see SIGPIPE)
"$sphlab" plugins viscosity --plugin "$lib" > "$work/list.txt"
grep -q "example_morris_laminar" "$work/list.txt"
"$sphlab" plugins observer --json --plugin "$lib" > "$work/list.json"
grep -q '"example_max_speed"' "$work/list.json"

# Loaded from the scene's "plugins" (relative to the scene), and it damps the flow.
"$sphlab" run "$work/example/scene.json" --out "$work/viscous" -q
"$sphlab" run "$work/example/scene.json" --out "$work/inviscid" -q --set models.viscosity.0.nu=0
grep -q "example_max_speed" "$work/viscous/scene.resolved.json"
viscous=$(tail -n 1 "$work/viscous/max_speed.csv" | cut -d, -f2)
inviscid=$(tail -n 1 "$work/inviscid/max_speed.csv" | cut -d, -f2)
echo "max speed at t = 0.2 s: nu = 0.01: $viscous m/s, nu = 0: $inviscid m/s"
awk -v a="$viscous" -v b="$inviscid" 'BEGIN { exit !(a < 0.9 * b) }'

# The resolved scene records the absolute library path and reruns as is.
"$sphlab" run "$work/viscous/scene.resolved.json" --out "$work/again" -q
cmp "$work/viscous/max_speed.csv" "$work/again/max_speed.csv"

# Without the library the model is unknown, with a clear message and exit code 2.
status=0; "$sphlab" check "$work/viscous/scene.resolved.json" --set plugins=[] > "$work/err.txt" 2>&1 || status=$?
[ "$status" -eq 2 ] && grep -q "unknown viscosity 'example_morris_laminar'" "$work/err.txt"
# Something that is not a plugin is refused.
status=0; "$sphlab" plugins --plugin /usr/lib/x86_64-linux-gnu/libm.so.6 > "$work/err.txt" 2>&1 || status=$?
[ "$status" -eq 2 ] && grep -q "registers no sphlab model" "$work/err.txt"
# The installed tree carries what the command needs beside it (share/sphlab), and the command
# finds its scripts there, not in the source tree it was built from.
for f in scripts/plot_study.py scripts/plot_dam_break.py scenes/dam_break_paper_5000.json \
         data/dambreak_2d/martin_moyce_1952_front.csv docs/plugins.md LICENSE CITATION.cff; do
  [ -f "$work/prefix/share/sphlab/$f" ] || { echo "not installed: share/sphlab/$f"; exit 1; }
done
cat > "$work/study.json" <<JSON
{"name": "installed", "base": "$work/prefix/share/sphlab/scenes/dam_break_paper_800_alpha0.06.json",
 "set": {"run.t_end": 0.01, "models.observers": ["energy"]},
 "axes": [{"name": "alpha", "values": [{"label": "0.06", "set": {}}]}]}
JSON
"$sphlab" -v study "$work/study.json" --out "$work/study" > "$work/study.log" 2>&1
grep -q "plots: /usr/bin/python3 '$work/prefix/share/sphlab/scripts/plot_study.py'" "$work/study.log"
echo "external plugin: ok"
