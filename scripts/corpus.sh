#!/usr/bin/env bash
# Writes the measurement corpus of issues 11 and 13 into DIR: one project folder per mesh of
# examples/corpus.rs (procedural closed, open, holed and jittered meshes and the saddle grids),
# each with a twofold.toml at the defaults, and for the 1k-10k meshes the three `economy`
# settings as NAME-sheets, NAME-strips and NAME-tree (tree-shaped strips), and Blender's exports
# of tests/fixtures/blender at scale 50. The grids of 100k faces and more are put on a
# 1000 x 1000 sheet, everything else on A3.
#
#   scripts/corpus.sh DIR      then e.g.  twofold build DIR/ico5120/twofold.toml --no-cache
set -eu
dir=$(mkdir -p "$1" && cd "$1" && pwd)
here=$(cd "$(dirname "$0")/.." && pwd)
(cd "$here" && cargo run --quiet --release --example corpus -- "$dir")
manifest() { # folder mesh-file sheet [strips table lines...]
  local folder=$1 mesh=$2 sheet=$3; shift 3
  mkdir -p "$dir/$folder"
  {
    printf '[project]\nname = "%s"\n[paper]\nthickness = 0.38\nsheet = %s\n' "$folder" "$sheet"
    printf 'margin = 5.0\nspacing = 2.0\n'
    if [ $# -gt 0 ]; then printf '[strips]\n'; printf '%s\n' "$@"; fi
    printf '[[model]]\nname = "%s"\nmesh = "../%s"\nscale = %s\n' "${mesh%.*}" "$mesh" "${scale:-1.0}"
  } > "$dir/$folder/twofold.toml"
}
for mesh in ico1280 ico5120 torus jit1 jit2 jtorus sine gridhole hypar930; do
  manifest "$mesh" "$mesh.obj" '"A3"'
  manifest "$mesh-sheets" "$mesh.obj" '"A3"' 'economy = "sheets"'
  manifest "$mesh-strips" "$mesh.obj" '"A3"' 'economy = "strips"'
  manifest "$mesh-tree" "$mesh.obj" '"A3"' 'shape = "tree"'
done
for mesh in grid25088 grid49928; do manifest "$mesh" "$mesh.obj" '"A3"'; done
for mesh in grid100k grid300k; do manifest "$mesh" "$mesh.obj" '[1000, 1000]'; done
for file in "$here"/tests/fixtures/blender/*.{obj,ply,stl,glb}; do
  cp "$file" "$dir/"; name=$(basename "$file"); scale=50.0 manifest "blender-${name%.*}" "$name" '"A3"'
done
