"""The executive's progress on disk: stations done and the start point, so a restart continues
where it was. One JSON file, replaced atomically (temporary file in the same folder, fsync, rename,
fsync of the folder): a crash leaves either the old or the new file, never half of one. This is
the executive's own state, rewritten on purpose; it is not an inspection output (those are never
overwritten, docs/CONTRACTS.md 8.4)."""
import json
import os
import tempfile

VERSION = 1


class ProgressStore:
    def __init__(self, path, plan_key):
        """plan_key: what the progress belongs to (the turbine/inspection parameters); a file
        written for another plan is ignored (logged by the caller), never mixed in."""
        self.path, self.plan_key = path, plan_key
        self.ignored_reason = ""

    def load(self):
        if not self.path or not os.path.isfile(self.path):
            return None
        try:
            with open(self.path) as f:
                d = json.load(f)
        except (OSError, ValueError) as e:
            self.ignored_reason = "unreadable progress file %s: %s" % (self.path, e)
            return None
        if d.get("version") != VERSION or d.get("plan_key") != self.plan_key:
            self.ignored_reason = ("progress file %s belongs to another plan (or version): "
                                   "starting from the first station" % self.path)
            return None
        return d

    def save(self, d):
        if not self.path:
            return
        d = dict(d, version=VERSION, plan_key=self.plan_key)
        folder = os.path.dirname(os.path.abspath(self.path))
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".progress.", dir=folder)
        try:
            with os.fdopen(fd, "w") as f:
                json.dump(d, f, indent=1)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
