"""An in-memory least-recently-used cache bounded in bytes, not in entries.

``functools.lru_cache(maxsize=n)`` bounds the number of entries, so a cache of arrays whose
size depends on the input (a sensor's predictor grows with its preview and its record) can
hold gigabytes. :func:`bytes_lru` keeps entries until their total size (``size_of`` of each
result) would pass ``max_bytes``, then drops the least recently used; a single result larger
than the bound is returned but not kept.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict

__all__ = ["bytes_lru"]


def bytes_lru(max_bytes: int, size_of):
    """Decorator: memoize a function of hashable arguments within ``max_bytes``."""
    def decorate(fn):
        entries: OrderedDict = OrderedDict()
        lock = threading.Lock()
        state = {"bytes": 0, "hits": 0, "misses": 0}

        @functools.wraps(fn)
        def wrapper(*args):
            with lock:
                if args in entries:
                    entries.move_to_end(args)
                    state["hits"] += 1
                    return entries[args][0]
            value = fn(*args)
            size = int(size_of(value))
            with lock:
                state["misses"] += 1
                if size <= max_bytes and args not in entries:
                    entries[args] = (value, size)
                    state["bytes"] += size
                    while state["bytes"] > max_bytes:
                        _, (_, s) = entries.popitem(last=False)
                        state["bytes"] -= s
            return value

        def cache_clear():
            with lock:
                entries.clear()
                state["bytes"] = 0

        def cache_info() -> dict:
            with lock:
                return {"entries": len(entries), "bytes": state["bytes"],
                        "max_bytes": max_bytes, "hits": state["hits"],
                        "misses": state["misses"]}

        wrapper.cache_clear = cache_clear
        wrapper.cache_info = cache_info
        return wrapper

    return decorate
