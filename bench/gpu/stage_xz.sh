#!/usr/bin/env bash
# Stage warp-lang for a GPU machine without a package index, in TWO transfers: the wheel's
# files less its examples and tests, as one xz-compressed tar (~102 MB for warp 1.19 and 1.20), split into
# .gpu/p (58 MB, with stash.sh; a call carries at most 64 MB with the working tree) and .gpu/q (the rest, with install.sh and the trimesh wheel).
# Optional extra paths (e.g. a run directory to resume, up to ~22 MB compressed) ride along in
# .gpu/q as extra.tar.xz and are unpacked into the project root by install.sh:
#   bash bench/gpu/stage_xz.sh [PATH ...]          (from the project root; downloads the wheel once into .gpu/dl)
# On the GPU machine, two calls back to back:
#   carry .gpu/p:  bash .gpu/p/stash.sh
#   carry .gpu/q:  . .gpu/q/install.sh && python3 bench/...
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
grep -qx '/.gpu/' .git/info/exclude 2>/dev/null || printf '\n/.gpu/\n' >> .git/info/exclude
ver="${WARP_VERSION:-1.20.1}"; py="${GPU_PYTHON:-3.12}"      # the GPU machine's Python
mkdir -p .gpu/dl
whl=$(ls .gpu/dl/warp_lang-"$ver"-*.whl 2>/dev/null | head -1 || true)
if [ -z "$whl" ]; then
  python3 -m pip download -q --no-deps --only-binary=:all: --python-version "$py" --implementation cp \
    --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 \
    -d .gpu/dl "warp-lang==$ver"
  whl=$(ls .gpu/dl/warp_lang-"$ver"-*.whl | head -1)
fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/site"; (cd "$tmp/site" && unzip -q "$OLDPWD/$whl" && rm -rf warp/examples warp/tests)
tar cf - -C "$tmp/site" . | xz -T2 -6 > "$tmp/site.tar.xz"
rm -rf .gpu/p .gpu/q; mkdir -p .gpu/p .gpu/q
split -b 58000000 -d "$tmp/site.tar.xz" "$tmp/part."
mv "$tmp/part.00" .gpu/p/part.a; mv "$tmp/part.01" .gpu/q/part.b
python3 -m pip download -q --no-deps --only-binary=:all: -d .gpu/q trimesh
[ $# -gt 0 ] && tar cf - "$@" | xz -T2 -3 > .gpu/q/extra.tar.xz
cat > .gpu/p/stash.sh <<'SH'
#!/usr/bin/env bash
set -e; S=/tmp/warptribo-gpu; mkdir -p "$S"; cp "$(dirname "$0")"/part.a "$S"/; ls -l "$S"
SH
cat > .gpu/q/install.sh <<'SH'
#!/usr/bin/env bash
# source from the project root, after .gpu/p/stash.sh ran on the same machine
S=/tmp/warptribo-gpu
if [ ! -f "$S/site/warp/__init__.py" ]; then
  mkdir -p "$S/site" && cat "$S/part.a" .gpu/q/part.b | xz -d | tar x -C "$S/site" || return 1
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target "$S/site" .gpu/q/*.whl || return 1
fi
# extra paths once per machine (a later call must not put an older run directory back)
if [ -f .gpu/q/extra.tar.xz ] && [ ! -f "$S/extra.done" ]; then xz -dc .gpu/q/extra.tar.xz | tar x && touch "$S/extra.done"; fi
export PYTHONPATH="$S/site:$PWD" WARP_CACHE_PATH=/tmp/warp-cache PYTHONUNBUFFERED=1
python3 -c "import warp as wp; wp.init(); print('warp', wp.__version__, [str(d) for d in wp.get_cuda_devices()])"
SH
du -sh .gpu/p .gpu/q
echo "carry sizes must stay under 64 MiB with the working tree: $(git ls-files -z | du -cb --files0-from=- | tail -1)"
