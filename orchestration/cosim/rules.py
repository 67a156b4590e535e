"""What a domain adds to the connection rules of an FMI importer, as data the system carries.

The core connects any FMI system by the rules every importer has (:mod:`orchestration.cosim.system`):
one producer per input, matching types and units.  A domain may know more: that a component
fills a *role*, what a role must declare, which unfed inputs are normal, which name an FMU's
own variable has in the domain's vocabulary.  :class:`Rules` is that knowledge, passed in
``SystemConfig.rules``; the core's default, :data:`NO_RULES`, knows none of it.  The crane's
rules (its signal contract) are :class:`orchestration.crane.rules.CraneRules`.

A rule set is a class with these five methods; subclass :class:`Rules` and override what the
domain knows.  It travels with its configuration to sweep workers, so it must pickle (a
module-level class with plain attributes does).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, AbstractSet, Optional, Sequence

if TYPE_CHECKING:
    from orchestration.cosim.system import ComponentInfo, Port


class Rules:
    """No rules beyond an FMI importer's: every method says "nothing to add"."""

    def role_of(self, component: str) -> Optional[str]:
        """The role a component named ``component`` fills (None: no role)."""
        return None

    def problems(self, info: ComponentInfo, connected: AbstractSet[Port]) -> list[str]:
        """What the domain asks of component ``info`` and it does not give, one message each.

        ``connected`` holds the ports that a connection joins (their units were checked there).
        """
        return []

    def quiet(self, info: ComponentInfo, port: Port) -> bool:
        """True if input ``port`` of ``info``, fed by nothing, keeps its start value without a warning."""
        return False

    def unfed_problems(self, info: ComponentInfo, unfed: Sequence[Port],
                       components: Sequence[ComponentInfo]) -> list[str]:
        """Why inputs ``unfed`` of ``info``, which nothing feeds, cannot be what the user meant.

        One message per input (empty: they keep their start values, with a warning).  A domain
        that knows which signal each role reads can tell a misnamed input from a spare one.
        """
        return []

    def system_name(self, here: ComponentInfo, own: str, there: ComponentInfo, theirs: str) -> Optional[str]:
        """The system name that variable ``own`` of ``here`` takes because an explicit connection
        joins it to variable ``theirs`` of ``there`` (None: it keeps its own name)."""
        return None

    def __eq__(self, other: object) -> bool:
        # two rule sets of one class with the same settings are the same rules (configurations
        # compare equal after a round trip through a sweep worker)
        return type(other) is type(self) and vars(other) == vars(self)

    def __hash__(self) -> int:
        return hash(type(self))

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


#: the default of a SystemConfig: an FMI importer's rules only
NO_RULES = Rules()

__all__ = ["Rules", "NO_RULES"]
