"""The demo behind `make demo`: runs the most complete pipeline the package has."""

import violinhand

NOTE_NAMES = ["C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"]


def note_name(midi: int) -> str:
    return f"{NOTE_NAMES[midi % 12]}{midi // 12 - 1}"


def main() -> None:
    violin = violinhand.Violin()
    print("Where each note of G major (G3-G5) can be stopped on a 4/4 violin:")
    print(f"{'note':>5}  {'string':>6}  {'semitones':>9}  {'from nut (mm)':>13}")
    for midi in [55, 57, 59, 60, 62, 64, 66, 67, 69, 71, 72, 74, 76, 78, 79]:
        for string, semitones in violin.placements(midi):
            if semitones > 12:
                continue
            x_mm = 1000 * violin.stop_point(string, semitones).x_m
            print(f"{note_name(midi):>5}  {'GDAE'[string]:>6}  {semitones:>9}  {x_mm:>13.1f}")


if __name__ == "__main__":
    main()
