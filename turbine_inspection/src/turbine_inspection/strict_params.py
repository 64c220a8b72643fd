"""Strict parameter reading for this package's nodes (docs/CONTRACTS.md 8.1): a required key of
the private namespace, its type (an int is accepted for a float, nothing else is converted), a
check; `finish()` also names every key under the namespace that was never read. Uses the
lead's `param_loader` package when it is installed; this module is the same rule for the time it
is not (remove it then)."""


class StrictParams:
    def __init__(self, get_all, ns_name):
        """get_all(): dict of the private namespace (rospy.get_param('~')); ns_name for messages."""
        self.values = get_all() or {}
        self.ns = ns_name
        self.read = set()
        self.errors = []
        self.loaded = []

    def _lookup(self, key):
        node = self.values
        for part in key.split("/"):
            if not isinstance(node, dict) or part not in node:
                return False, None
            node = node[part]
        return True, node

    def require(self, key, kind, check=None, why=""):
        found, v = self._lookup(key)
        self.read.add(key)
        if not found:
            self.errors.append("missing parameter %s/%s" % (self.ns, key))
            return None
        if kind is float and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        ok_type = isinstance(v, kind) and (kind is bool or not isinstance(v, bool))
        if kind is list:
            ok_type = isinstance(v, list)
        if not ok_type:
            self.errors.append("parameter %s/%s must be %s, got %r" % (self.ns, key,
                                                                      kind.__name__, v))
            return None
        if check is not None and not check(v):
            self.errors.append("parameter %s/%s = %r: %s" % (self.ns, key, v, why or "invalid"))
            return None
        self.loaded.append((key, v))
        return v

    def subtree(self, key):
        """Mark every key under `key` as read and return it (a dict another loader validates)."""
        found, v = self._lookup(key)
        if not found or not isinstance(v, dict):
            self.errors.append("missing parameter group %s/%s" % (self.ns, key))
            return {}

        def mark(prefix, d):
            for k, x in d.items():
                if isinstance(x, dict):
                    mark(prefix + k + "/", x)
                else:
                    self.read.add(prefix + k)
        mark(key + "/", v)
        self.loaded.append((key, v))
        return v

    def finish(self):
        """(ok, list of error strings); unknown keys are errors."""
        def walk(prefix, d):
            for k, x in d.items():
                if isinstance(x, dict):
                    yield from walk(prefix + k + "/", x)
                else:
                    yield prefix + k
        unknown = sorted(k for k in walk("", self.values) if k not in self.read)
        for k in unknown:
            self.errors.append("unknown parameter %s/%s (typo?)" % (self.ns, k))
        return not self.errors, list(self.errors)
