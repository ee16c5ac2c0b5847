"""A file of finished tasks by key (``--cache`` of ``monopile-cmg operability``): the
tasks' results kept as they finish, each with its SHA-256 (an edited entry is computed
again, never served), the compute time of each phase beside them, the file marked as this
cache's (a JSON file of the user's is never taken for one), written atomically."""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

__all__ = ["Cache", "digest", "run_cached"]


class Cache:
    """Finished tasks by key, in a JSON file rewritten (atomically) after each; beside them,
    under ``"__timing__"``, the compute seconds of each phase as measured by the runs that
    did the work (so that a run served from the cache can still say what the work cost)."""

    TIMING = "__timing__"
    DIGESTS = "__sha256__"          # each entry's digest: an edited entry is not served
    FORMAT = "__format__"           # the mark of this command's cache: nothing else is taken
    MARK = "monopile-cmg operability cache 1"
    SPECIAL = (TIMING, DIGESTS, FORMAT)

    def __init__(self, path):
        from gyro_env._util.files import read_json
        self.path = Path(path) if path else None
        self.data = {}
        if self.path is not None:
            where = self.path.parent if str(self.path.parent) else Path(".")
            if not where.is_dir() or not os.access(where, os.W_OK | os.X_OK) or (
                    self.path.exists() and not os.access(self.path, os.W_OK)):
                raise ValueError(f"--cache {self.path}: cannot be written here (checked "
                                 "before any work)")
        if self.path is not None and self.path.exists():
            self.data = read_json(self.path, "--cache")
            if not isinstance(self.data, dict) or self.data.get(self.FORMAT) != self.MARK \
                    or not isinstance(self.data.get(self.TIMING, {}), dict):
                raise ValueError(f"--cache {self.path}: not a cache file of this command (it "
                                 "is left as it is; name a new file)")
            digests = self.data.get(self.DIGESTS)
            digests = digests if isinstance(digests, dict) else {}
            changed = [k for k in self.data if k not in self.SPECIAL
                       and digests.get(k) != digest(self.data[k])]
            for k in changed:
                del self.data[k]
            if changed:
                print(f"note: --cache {self.path}: {len(changed)} entries changed since they "
                      "were written (or from an older version); computing them again",
                      file=sys.stderr)
        self.data[self.FORMAT] = self.MARK
        self.data[self.DIGESTS] = {k: digest(v) for k, v in self.data.items()
                                   if k not in self.SPECIAL}
        self.hits = self.misses = 0

    @property
    def timing(self) -> dict:
        return self.data.setdefault(self.TIMING, {})

    def put(self, key, value) -> None:
        self.data[key] = value
        self.data[self.DIGESTS][key] = digest(value)
        self._save()

    def _save(self) -> None:
        if self.path is not None:
            tmp = self.path.with_name(self.path.name + ".tmp")
            tmp.write_text(json.dumps(self.data))
            os.replace(tmp, self.path)


def digest(value) -> str:
    import hashlib
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()


def run_cached(cache: Cache, fn, jobs: list, keys: list, workers: int, desc: str) -> list:
    from gyro_env.agents._pool import run_tasks
    todo = [j for j, k in enumerate(keys) if k not in cache.data]
    cache.hits += len(keys) - len(todo)
    cache.misses += len(todo)
    if todo:
        last = [time.perf_counter()]

        def store(i, r):                       # wall seconds since the previous result
            now = time.perf_counter()
            cache.data[keys[todo[i]]] = r
            cache.data[cache.DIGESTS][keys[todo[i]]] = digest(r)
            cache.timing[desc] = cache.timing.get(desc, 0.0) + (now - last[0])
            last[0] = now
            cache._save()
        run_tasks(fn, [jobs[j] for j in todo], workers=workers, progress=True, desc=desc,
                  on_result=store)
    return [cache.data[k] for k in keys]
