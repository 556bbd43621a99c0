"""Values held in a Drake abstract state, cheap to clone.

Drake clones an abstract value whenever an update event prepares the next
state and whenever a state output port is evaluated; for a Python object the
clone is ``copy.deepcopy``, which for a table of tracks or the planner's
memory costs tens of microseconds per control step in Python's generic copy
machinery. The updates here never modify a held value in place: they build a
new one (new arrays, a new list) and ``set_value`` it. A clone may then share
the arrays, and a shallow copy is enough.
"""


class SharedArrays:
    """Mixin for dataclasses held in abstract state whose updates never modify a
    held value (nor its arrays or lists) in place: ``copy.deepcopy`` makes a
    shallow copy.

    The shallow copy is what ``copy.copy`` makes of a dataclass (a new
    instance with the same attribute dictionary), without the generic
    ``__reduce_ex__`` round trip."""

    def __copy__(self):
        clone = object.__new__(type(self))
        clone.__dict__.update(self.__dict__)
        return clone

    def __deepcopy__(self, memo):
        return self.__copy__()
