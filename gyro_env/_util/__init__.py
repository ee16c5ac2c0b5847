"""Private utilities: input checks' companions, bounded file readers, output folders, the
compiled-code cache, optional extras, source hashes. Not part of the public API."""
