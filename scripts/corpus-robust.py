#!/usr/bin/env python3
"""Writes tests/it/corpus/10-robust.txt: instructions in the styles of issue 28 (hedges, openings,
trailing clauses, doubled words, shared nouns, pronouns, superlatives, "the other", "but",
"as well as", "everything", negations and unplannable words refused by name), each with the
program it must give in the corpus's compact form. The templates are written here; every line is
checked by tests/it/corpus.rs. Deterministic (seeded), so re-running it gives the same file.

Usage: scripts/corpus-robust.py
"""

import os
import random

COLOURS = ["red", "blue", "green", "yellow", "purple", "orange", "pink", "white", "gray", "brown", "cyan"]
NOUNS = [("cube", "cubes"), ("ring", "rings"), ("cylinder", "cylinders"), ("bowl", "bowls"),
         ("plate", "plates"), ("star", "stars"), ("block", "blocks")]
RELATIONS = [("left of", "left"), ("to the left of", "left"), ("right of", "right"),
             ("to the right of", "right"), ("behind", "behind"), ("in front of", "front"),
             ("in", "inside"), ("into", "inside"), ("inside", "inside")]
SHAPES = [("in a circle", "circle"), ("in a line", "line"), ("in a row", "line")]
ADVERBS = ["slightly", "carefully", "quickly", "gently", "roughly", "basically", "probably", "really",
           "approximately", "neatly"]
TRAILING = ["when you are done", "when you're finished", "if possible", "if you can", "once you are ready",
            "when you get a chance"]
OPENINGS = ["would it be possible to", "okay so basically", "hey robot,", "um,", "so yeah,",
            "would you be so kind as to", "if you could,", "when you have a moment,"]
UNPLANNED = ["between", "next to", "under", "beneath", "near", "beside", "across from", "close to",
             "away from", "opposite", "around", "over"]
SUPERLATIVES = [("leftmost", "left"), ("rightmost", "right"), ("frontmost", "front"), ("left-most", "left")]


def pick_two(rng, items):
    a, b = rng.sample(items, 2)
    return a, b


def main():
    rng = random.Random(28)
    lines = {}

    def add(kind, text, program):
        lines.setdefault(kind, {})[text] = program

    def obj(rng):
        return rng.choice(COLOURS), rng.choice(NOUNS)[0]

    def two(rng):
        """Two different objects: a subject and its reference."""
        while True:
            a, b = obj(rng), obj(rng)
            if a != b:
                return a, b

    for _ in range(60):
        (c1, n1), (c2, n2) = two(rng)
        words, concept = rng.choice(RELATIONS)
        adv = rng.choice(ADVERBS)
        want = f"{concept}({c1} {n1}, {c2} {n2})"
        where = rng.randrange(3)
        if where == 0:
            add("Adverbs and hedges", f"{adv} put the {c1} {n1} {words} the {c2} {n2}", want)
        elif where == 1:
            add("Adverbs and hedges", f"put the {c1} {n1} {adv} {words} the {c2} {n2}", want)
        else:
            add("Adverbs and hedges", f"move the {c1} {n1} {words} the {c2} {n2} {adv}", want)
        add("Trailing clauses of time and condition",
            f"put the {c1} {n1} {words} the {c2} {n2} {rng.choice(TRAILING)}", want)
        add("Openings before the verb", f"{rng.choice(OPENINGS)} put the {c1} {n1} {words} the {c2} {n2}", want)
        doubled = rng.choice([f"put the the {c1} {n1} {words} the {c2} {n2}",
                              f"put the {c1} {c1} {n1} {words} the {c2} {n2}",
                              f"put put the {c1} {n1} {words} the {c2} {n2}"])
        add("Doubled words", doubled, want)
        add("Pronouns", rng.choice([
            f"pick up the {c1} {n1} and put it {words} the {c2} {n2}",
            f"take the {c1} {n1}, then place it {words} the {c2} {n2}",
            f"grab the {c1} {n1} and move it {words} the {c2} {n2}",
            f"the {c1} {n1}, put it {words} the {c2} {n2}",
        ]), want)
    for _ in range(45):
        (ca, cb) = pick_two(rng, COLOURS)
        noun, plural = rng.choice(NOUNS)
        c2, n2 = obj(rng)
        words, concept = rng.choice(RELATIONS)
        add("Shared nouns", f"put the {ca} and the {cb} {noun} {words} the {c2} {n2}",
            f"{concept}(({ca} {noun} + {cb} {noun}), {c2} {n2})")
        add("Shared nouns", f"put the {ca} and {cb} {plural} {words} the {c2} {n2}",
            f"{concept}((every {ca} {plural} + every {cb} {plural}), {c2} {n2})")
        cc = rng.choice([c for c in COLOURS if c not in (ca, cb)])
        shape_words, shape = rng.choice(SHAPES)
        add("Shared nouns", f"arrange the {ca}, {cb} and {cc} {plural} {shape_words}",
            f"{shape}((every {ca} {plural} + every {cb} {plural} + every {cc} {plural}))")
    for _ in range(40):
        (c1, n1) = obj(rng)
        noun2 = rng.choice(NOUNS)[0]
        sup, concept = rng.choice(SUPERLATIVES)
        words, rel = rng.choice(RELATIONS)
        add("Superlatives", f"put the {c1} {n1} {words} the {sup} {noun2}", f"{rel}({c1} {n1}, {noun2} [{concept}: others])")
        (c3, n3) = obj(rng)
        add("Superlatives", f"put the {sup} {noun2} {words} the {c3} {n3}", f"{rel}({noun2} [{concept}: others], {c3} {n3})")
    for _ in range(35):
        c1 = rng.choice(COLOURS)
        noun, plural = rng.choice(NOUNS[:3])
        cb = rng.choice(COLOURS)
        shape_words, shape = rng.choice(SHAPES)
        add("The others", f"put the {c1} {noun} in the {cb} bowl and the other {plural} {shape_words}",
            f"inside({c1} {noun}, {cb} bowl) ; {shape}(every other {plural})")
        (c1, n1), (c2, n2), (c3, n3) = obj(rng), obj(rng), obj(rng)
        (w1, r1), (w2, r2) = rng.choice(RELATIONS[:6]), rng.choice(RELATIONS[:6])
        add("But and as well as", f"put the {c1} {n1} {w1} the {c2} {n2} but {w2} the {c3} {n3}",
            f"{r1}({c1} {n1}, {c2} {n2}) ; {r2}({c1} {n1}, {c3} {n3})")
        add("But and as well as", f"put the {c1} {n1} as well as the {c2} {n2} {w2} the {c3} {n3}",
            f"{r2}(({c1} {n1} + {c2} {n2}), {c3} {n3})")
    for shape_words, shape in SHAPES:
        for frame in ["put everything", "arrange everything", "please put everything", "move everything"]:
            add("Everything", f"{frame} {shape_words}", f"{shape}(every everything)")
    for _ in range(45):
        (c1, n1), (c2, n2) = two(rng)
        words, concept = rng.choice(RELATIONS)
        bad = rng.choice(UNPLANNED)
        add("Unplannable relations, refused by name", f"put the {c1} {n1} {bad} the {c2} {n2}", f'error "{bad}"')
        neg = rng.choice([("that is not", "not"), ("that isn't", "isn't"), ("which is not", "not")])
        add("Negations, refused by name", f"put the {n1} {neg[0]} {c1} {words} the {c2} {n2}", f'error "{neg[1]}"')
        add("Negations, refused by name", f"put every {n1} except the {c1} one {words} the {c2} {n2}", 'error "except"')
    out = ["# Generated by scripts/corpus-robust.py: the styles of issue 28, each with its program."]
    for kind, entries in lines.items():
        out.append("")
        out.append(f"# {kind}.")
        out.extend(f"{text} => {program}" for text, program in entries.items())
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "it", "corpus", "10-robust.txt")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")
    print(f"wrote {sum(len(e) for e in lines.values())} instructions to {path}")


if __name__ == "__main__":
    main()
