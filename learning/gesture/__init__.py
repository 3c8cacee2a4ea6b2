"""Text to co-speech gestures (D6.5 § 5.2): data readers, the synthetic corpus, the GAN, its metrics and synthesis."""
