"""Seen instances of an attributed goal's category are named as such in frontier descriptions."""

from openfmnav.exploration.attributes import (
    AttributedGoal,
    attributed_goals,
    mark_other_instances,
)
from openfmnav.types import AreaDescription, AreaObject, TargetObject

BEIGE = AttributedGoal("beige toilet", "toilet", ("beige",))


def test_attributed_goals_keep_only_proposals_with_attributes():
    goals = attributed_goals(
        [TargetObject("toilet", {"color": "beige"}), TargetObject("sink"), "bed"]
    )
    assert goals == [BEIGE]


def test_same_category_labels_are_marked_and_others_kept():
    labels = ["toilet", "bathtub", "white toilet", "toilet paper"]
    marked = mark_other_instances(labels, [BEIGE])
    assert marked == [
        AreaObject("toilet", ("beige",)),
        AreaObject("bathtub"),
        AreaObject("white toilet", ("beige",)),
        AreaObject("toilet paper"),
    ]
    assert [str(o) for o in marked] == [
        "toilet that is not beige",
        "bathtub",
        "white toilet that is not beige",
        "toilet paper",
    ]


def test_nothing_is_marked_where_the_goal_itself_is_mapped_or_without_attributed_goals():
    marked = mark_other_instances(["toilet", "beige toilet"], [BEIGE])
    assert marked == [AreaObject("toilet"), AreaObject("beige toilet")]
    assert mark_other_instances(["toilet"], []) == [AreaObject("toilet")]


def test_two_goals_of_one_category_join_their_values():
    white = AttributedGoal("white toilet", "toilet", ("white",))
    (marked,) = mark_other_instances(["toilet"], [BEIGE, white])
    assert marked.not_values == ("beige", "white")
    assert str(marked) == "toilet that is not beige or white"
    text = AreaDescription.of([marked, "sink"]).text
    assert text == "This area contains toilet that is not beige or white and sink."
