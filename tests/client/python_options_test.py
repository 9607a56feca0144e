"""The Python client's options (client/python/shellsmooth_client.py _options) carry every
SmoothOptions field by name, max_move included: set, it is on the wire; not given, it is unset
(the limit off). Usage: python_options_test.py BUILD_DIR SOURCE_DIR"""
import os
import sys

build_dir, source_dir = sys.argv[1], sys.argv[2]
sys.path[:0] = [os.path.join(build_dir, "python"), os.path.join(source_dir, "client", "python")]

import shellsmooth_client  # noqa: E402

limited = shellsmooth_client._options(max_move=0.2, stage="STAGE_BOTH")
assert limited.HasField("max_move"), limited
assert limited.max_move == 0.2, limited.max_move
assert limited.stage == 3, limited.stage
free = shellsmooth_client._options(stage="STAGE_BOTH")
assert not free.HasField("max_move"), free
try:
    shellsmooth_client._options(max_moves=0.2)
except ValueError as e:
    assert "max_moves" in str(e), e
else:
    raise AssertionError("a misspelt option was accepted")
print("ok")
