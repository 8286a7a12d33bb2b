"""tests/_doc_numbers.py: which numbers of a document's prose its phrases hold."""

from __future__ import annotations

from _doc_numbers import and_list, prose, span, unchecked


def test_code_links_and_dates_are_not_prose():
    text = "Run `--n 8000` on 2026-12-24, see [a](docs/3.md).\n```\nmake 5\n```"
    assert unchecked(text, []) == ([], [])


def test_a_number_outside_every_phrase_is_loose_and_a_missing_phrase_is_named():
    missing, loose = unchecked("regret 0.071 at 10 % labeled", ["regret 0.071"])
    assert missing == [] and len(loose) == 1 and "10" in loose[0]
    assert unchecked("regret 0.051", ["regret 0.071"])[0] == ["regret 0.071"]


def test_a_phrase_may_wrap():
    assert unchecked("regret\n0.071 /\n0.067", ["regret 0.071 / 0.067"]) == ([], [])


def test_an_exploratory_sentence_holds_its_numbers_only_with_its_command():
    held = "It took 3 min 21 s (exploratory: `make demo`). Then 4 more."
    assert unchecked(held, ["Then 4 more."]) == ([], [])
    bare = "It took 3 min 21 s (exploratory). Then 4 more."
    assert len(unchecked(bare, ["Then 4 more."])[1]) == 2  # 3 and 21
    decimals = "An exploratory 0.5 and 0.25 from `python -m bench.x`. Then 0.3 more."
    assert len(unchecked(decimals, [])[1]) == 1  # a decimal point ends no sentence


def test_the_renderings():
    assert span([0.312, 0.243, 0.241], 2) == "0.24–0.31"
    assert and_list([1, 3, 5]) == "1, 3 and 5" and and_list([4]) == "4"
    assert prose("a  `python -m x`\n b") == "a COMMAND b"


def test_a_file_of_a_commit_the_checkout_lacks_skips_saying_so():
    import pytest
    from _doc_numbers import at_commit

    with pytest.raises(pytest.skip.Exception, match="needs 0000000 in the checkout's history"):
        at_commit("0000000", "README.md")
    assert at_commit("HEAD", "README.md").startswith("# SSNP doors")


def test_the_number_formats():
    from _doc_numbers import pct, percent, signed

    assert (percent(0.805), percent(1.0), pct(0.1), pct(0.025)) == (
        "80.5 %",
        "100 %",
        "10 %",
        "2.5 %",
    )
    assert (signed(-0.3351), signed(0.016), signed(14.04, 1)) == ("−0.335", "+0.016", "+14.0")


def test_a_change_of_a_rendered_number_fails_and_a_missing_before_is_an_error():
    import pytest
    from _doc_numbers import assert_change_fails, assert_rendered

    assert_rendered("regret 0.071 here", ["regret 0.071"])
    assert_change_fails("regret 0.071 here", "0.071", "0.051", ["regret 0.071"])
    with pytest.raises(AssertionError):
        assert_change_fails("regret 0.071 here", "0.071", "0.071", ["regret 0.071"])
    with pytest.raises(AssertionError):
        assert_change_fails("regret 0.071 here", "0.99", "0.98", ["regret 0.071"])


def test_a_table_ends_its_rows_unless_an_exploratory_caption_runs_into_it():
    from _doc_numbers import bounded

    measured = "The runs:\n\n| a | 1 |\n| b | 2 |\n\n## Next 3"
    assert bounded(measured) == "The runs:\n\n| a | 1 |.\n| b | 2 |.\n\n## Next 3."
    caption = (
        "The exploratory runs, `python -m bench.x`, all:\n\n```\nx\n```\n\n| a | 1 |\n| b | 2 |"
    )
    assert unchecked(bounded(caption), []) == ([], [])
    assert len(unchecked(bounded(caption.replace("xploratory", "arly")), [])[1]) == 2
    ended = caption.replace("all:", "all.")  # a caption that ends is not the table's sentence
    assert len(unchecked(bounded(ended), [])[1]) == 2
