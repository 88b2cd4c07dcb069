This is not XML, just a note saying the model is elsewhere.
