"""Academic integrity at class scale, for the instructor only: answers that fit another student's
variant (copied values) and answer cells that match across submissions (copied code)."""
