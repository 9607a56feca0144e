"""The Python client's options (client/python/shellsmooth_client.py _options) carry every
SmoothOptions field by name, max_move included: set, it is on the wire; not given, it is unset
(the limit off); fix_sets as a list, select (a message field) from a dict, misspelt names
refused. Usage: python_options_test.py BUILD_DIR SOURCE_DIR"""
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
# Named sets and a selection: a message-typed field from a dict.
held = shellsmooth_client._options(fix_sets=["Flange", "9"], select=dict(part_ids=[1, 5]))
assert list(held.fix_sets) == ["Flange", "9"], held
assert held.HasField("select") and list(held.select.part_ids) == [1, 5], held
by_set = shellsmooth_client._options(select=dict(sets=["A"]))
assert list(by_set.select.sets) == ["A"] and not by_set.select.part_ids, by_set
assert not shellsmooth_client._options().HasField("select")
assert shellsmooth_client._options(select={}).HasField("select")  # the server refuses it
bounds = shellsmooth_client._options(target=dict(metric="min_angle", comparison="COMPARISON_GREATER", value=20.0))
assert bounds.target.metric == "min_angle" and bounds.target.comparison == 2, bounds
try:
    shellsmooth_client._options(select=dict(part=[1]))
except ValueError as e:
    assert "select.part" in str(e), e
else:
    raise AssertionError("a misspelt select field was accepted")
print("ok")
