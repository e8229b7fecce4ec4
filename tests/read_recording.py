"""Reads a cell recording (.rrd) back with the Rerun SDK (rerun-sdk of
training/requirements.lock) and prints, as one JSON object, what it holds: the
recordings' application ids and, per entity path, the rows logged on a timeline,
the static rows, the timelines and the components. tests/tests/recording.rs runs it
with `training/run python tests/read_recording.py FILE.rrd`.

`RrdReader.store()` reads the file's footer, so a recording that was not closed
properly fails here with the reader's error.
"""

from __future__ import annotations

import json
import sys

from rerun.experimental import RrdReader


def summarise(path: str) -> dict:
    reader = RrdReader(path)
    entities: dict[str, dict] = {}
    for chunk in reader.store().stream():
        entry = entities.setdefault(chunk.entity_path, {"rows": 0, "static_rows": 0, "timelines": set(), "components": set()})
        entry["static_rows" if chunk.is_static else "rows"] += chunk.num_rows
        entry["timelines"].update(chunk.timeline_names)
        for field in chunk.to_record_batch().schema:
            component = (field.metadata or {}).get(b"rerun:component")
            if component is not None:
                entry["components"].add(component.decode())
    return {
        "application_ids": [r.application_id for r in reader.recordings()],
        "entities": {path: {**e, "timelines": sorted(e["timelines"]), "components": sorted(e["components"])} for path, e in sorted(entities.items())},
    }


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: read_recording.py FILE.rrd")
    print(json.dumps(summarise(sys.argv[1])))
