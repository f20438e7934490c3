<?xml version="1.0" encoding="utf-8"?>
<ModelMetadata version="1"><SRS>ENU:51.92,4.47</SRS></ModelMetadata>
