#!/bin/sh
# Fails, listing them, if any C++ file of the project includes a header by a path that climbs out of
# its directory ("../"): such an include would reach a layer's private headers around the include
# directories that the build gives each layer.
root="$1"
found=$(grep -rnE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[^"]*\.\./' \
  "$root/src" "$root/server" "$root/builder" "$root/bench" "$root/tests" --include='*.cpp' --include='*.h' --include='*.in')
if [ -n "$found" ]; then
  echo "includes by relative path:"
  echo "$found"
  exit 1
fi
echo "no include by relative path"
