"""Python jobs of perception: training the opponent-racket tracker (train_racket)."""
