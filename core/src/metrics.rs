//! Task Progress and Task Completion, as the paper defines them.
