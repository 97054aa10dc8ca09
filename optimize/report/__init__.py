"""What a person looks at: figures, the Markdown report, the rerun recording, TUM export."""
