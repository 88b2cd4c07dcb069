<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
  <Model name="arm">
  </Model>
</OpenSimDocument>
